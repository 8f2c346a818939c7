#include <tinyxml2.h>

#include <filesystem>
#include <system_error>

#include "grasplab/urdf_loader.hpp"

namespace fs = std::filesystem;

namespace grasplab {

std::vector<std::string> PackageResolver::splitPath(const std::string& colon_separated) {
  std::vector<std::string> dirs;
  std::string current;
  for (char c : colon_separated) {
    if (c == ':') {
      if (!current.empty()) dirs.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) dirs.push_back(current);
  return dirs;
}

void PackageResolver::addDirectories(const std::vector<std::string>& dirs) {
  package_path_.insert(package_path_.end(), dirs.begin(), dirs.end());
}

namespace {

// The <name> of a package.xml, or "" when unreadable.
std::string packageXmlName(const fs::path& package_xml) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(package_xml.string().c_str()) != tinyxml2::XML_SUCCESS) return "";
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root) return "";
  const tinyxml2::XMLElement* name = root->FirstChildElement("name");
  return (name && name->GetText()) ? std::string(name->GetText()) : std::string();
}

}  // namespace

std::string PackageResolver::findPackage(const std::string& name) const {
  std::error_code ec;
  for (const std::string& dir : package_path_) {
    const fs::path root(dir);
    if (fs::is_regular_file(root / "package.xml", ec) && packageXmlName(root / "package.xml") == name)
      return root.string();
    if (fs::is_directory(root / name, ec)) return (root / name).string();
  }
  // Second pass: folders whose package.xml names the package (folder name may differ).
  for (const std::string& dir : package_path_) {
    fs::directory_iterator it(dir, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
      if (!it->is_directory(ec)) continue;
      const fs::path xml = it->path() / "package.xml";
      if (fs::is_regular_file(xml, ec) && packageXmlName(xml) == name) return it->path().string();
    }
  }
  return "";
}

std::string PackageResolver::resolve(const std::string& uri, const std::string& base_dir, std::string* why) const {
  fs::path path;
  const std::string package_prefix = "package://";
  const std::string file_prefix = "file://";
  if (uri.rfind(package_prefix, 0) == 0) {
    const std::string rest = uri.substr(package_prefix.size());
    const std::size_t slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    if (name.empty()) {
      if (why) *why = "malformed package URI '" + uri + "'";
      return "";
    }
    const std::string package_dir = findPackage(name);
    if (package_dir.empty()) {
      if (why) {
        std::string dirs;
        for (const std::string& d : package_path_) dirs += (dirs.empty() ? "" : ":") + d;
        *why = "package '" + name + "' not found in the package path (" + (dirs.empty() ? "empty" : dirs) +
               "; set --package-path or GRASPLAB_PACKAGE_PATH)";
      }
      return "";
    }
    path = fs::path(package_dir) / (slash == std::string::npos ? std::string() : rest.substr(slash + 1));
  } else if (uri.rfind(file_prefix, 0) == 0) {
    path = fs::path(uri.substr(file_prefix.size()));
    if (path.is_relative()) path = fs::path(base_dir) / path;
  } else if (uri.find("://") != std::string::npos) {
    if (why) *why = "unsupported URI scheme in '" + uri + "' (use a path, file:// or package://)";
    return "";
  } else {
    path = fs::path(uri);
    if (path.is_relative()) path = fs::path(base_dir) / path;
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (why) *why = "file not found: " + path.string();
    return "";
  }
  return fs::absolute(path, ec).lexically_normal().string();
}

}  // namespace grasplab
