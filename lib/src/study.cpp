#include "grasplab/study.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "grasplab/version.hpp"
#include "text_table.hpp"

namespace grasplab {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// results.sqlite

class Database {
 public:
  explicit Database(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw InputError(SourceLocation{path, 0, 0, ""}, "cannot open the results database: " + why);
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  ~Database() { sqlite3_close(db_); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string why = err ? err : "unknown error";
      sqlite3_free(err);
      throw std::runtime_error("results database: " + why + " (in: " + sql.substr(0, 60) + ")");
    }
  }

  struct Statement {
    sqlite3_stmt* s = nullptr;
    ~Statement() { sqlite3_finalize(s); }
  };
  void prepare(Statement& st, const std::string& sql) {
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st.s, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("results database: ") + sqlite3_errmsg(db_));
  }
  sqlite3* handle() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS study (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
  condition_id TEXT NOT NULL,
  trial_index INTEGER NOT NULL,
  seed TEXT NOT NULL,
  outcome TEXT NOT NULL,
  reason TEXT NOT NULL,
  failed_step TEXT NOT NULL,
  peak_fingertip_force_n REAL,
  peak_wrist_force_n REAL,
  object_rise_m REAL,
  transport_error_m REAL,
  placement_error_m REAL,
  placement_tilt_rad REAL,
  touch_order TEXT NOT NULL,
  durations_json TEXT NOT NULL,
  metrics_json TEXT NOT NULL,
  samples_json TEXT NOT NULL,
  state_hashes_json TEXT NOT NULL,
  sim_time_s REAL,
  wall_time_s REAL,
  final_state_hash TEXT NOT NULL,
  in_hand_rotation_rad REAL,
  PRIMARY KEY (condition_id, trial_index));
)sql";

// Columns added after the first schema, with their types: a folder written before them gains them
// when a run resumes into it (ALTER TABLE), and reads them as NULL when only read (a merge source).
const std::vector<std::pair<std::string, std::string>> kAddedColumns = {{"in_hand_rotation_rad", "REAL"},
                                                                        {"peak_outer_link_force_n", "REAL"}};
// The columns of the first schema, in the order insertTrial binds and readRows reads them; the
// added columns follow.
const char* kFirstColumns =
    "condition_id, trial_index, seed, outcome, reason, failed_step, peak_fingertip_force_n, peak_wrist_force_n, object_rise_m, "
    "transport_error_m, placement_error_m, placement_tilt_rad, touch_order, durations_json, metrics_json, samples_json, "
    "state_hashes_json, sim_time_s, wall_time_s, final_state_hash";

json pairsToJson(const std::vector<std::pair<std::string, double>>& pairs) {
  json j = json::array();
  for (const auto& [k, v] : pairs) j.push_back({k, std::isfinite(v) ? json(v) : json(nullptr)});
  return j;
}
std::vector<std::pair<std::string, double>> pairsFromJson(const std::string& text) {
  std::vector<std::pair<std::string, double>> out;
  for (const json& e : json::parse(text)) out.emplace_back(e.at(0).get<std::string>(), e.at(1).is_null() ? NAN : e.at(1).get<double>());
  return out;
}
std::string hex64(std::uint64_t v) {
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << v;
  return s.str();
}

void bindReal(sqlite3_stmt* s, int i, double v) {
  if (std::isfinite(v)) sqlite3_bind_double(s, i, v);
  else sqlite3_bind_null(s, i);
}
void bindText(sqlite3_stmt* s, int i, const std::string& v) { sqlite3_bind_text(s, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT); }
double columnReal(sqlite3_stmt* s, int i) { return sqlite3_column_type(s, i) == SQLITE_NULL ? NAN : sqlite3_column_double(s, i); }
std::string columnText(sqlite3_stmt* s, int i) {
  const unsigned char* t = sqlite3_column_text(s, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

// The trials table's column names, in order.
std::vector<std::string> trialColumns(Database& db) {
  Database::Statement st;
  db.prepare(st, "PRAGMA table_info(trials)");
  std::vector<std::string> names;
  while (sqlite3_step(st.s) == SQLITE_ROW) names.push_back(columnText(st.s, 1));
  return names;
}

// Adds the columns of kAddedColumns that a results database written by an earlier GraspLab lacks.
void addMissingColumns(Database& db) {
  const std::vector<std::string> have = trialColumns(db);
  for (const auto& [name, type] : kAddedColumns)
    if (std::find(have.begin(), have.end(), name) == have.end()) db.exec("ALTER TABLE trials ADD COLUMN " + name + " " + type);
}

void insertTrial(Database& db, const TrialRecord& r) {
  Database::Statement st;
  db.prepare(st, std::string("INSERT INTO trials (") + kFirstColumns +
                     ", in_hand_rotation_rad, peak_outer_link_force_n) VALUES "
                     "(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21,?22)");
  bindText(st.s, 1, r.condition_id);
  sqlite3_bind_int(st.s, 2, r.trial_index);
  bindText(st.s, 3, std::to_string(r.seed));
  bindText(st.s, 4, r.outcome);
  bindText(st.s, 5, r.reason);
  bindText(st.s, 6, r.failed_step);
  bindReal(st.s, 7, r.peak_fingertip_force_n);
  bindReal(st.s, 8, r.peak_wrist_force_n);
  bindReal(st.s, 9, r.object_rise_m);
  bindReal(st.s, 10, r.transport_error_m);
  bindReal(st.s, 11, r.placement_error_m);
  bindReal(st.s, 12, r.placement_tilt_rad);
  bindText(st.s, 13, r.touch_order);
  bindText(st.s, 14, pairsToJson(r.durations_s).dump());
  bindText(st.s, 15, pairsToJson(r.metrics).dump());
  bindText(st.s, 16, pairsToJson(r.samples).dump());
  json hashes = json::array();
  for (const auto& [t, h] : r.state_hashes) hashes.push_back({t, hex64(h)});
  bindText(st.s, 17, hashes.dump());
  bindReal(st.s, 18, r.sim_time_s);
  bindReal(st.s, 19, r.wall_time_s);
  bindText(st.s, 20, hex64(r.final_state_hash));
  bindReal(st.s, 21, r.in_hand_rotation_rad);
  bindReal(st.s, 22, r.peak_outer_link_force_n);
  // One statement in autocommit mode: the row is durable when sqlite3_step returns.
  if (sqlite3_step(st.s) != SQLITE_DONE) throw std::runtime_error(std::string("results database: ") + sqlite3_errmsg(db.handle()));
}

std::vector<TrialRecord> readRows(Database& db) {
  Database::Statement st;
  // Named columns; those added since the folder was written read as NULL.
  const std::vector<std::string> have = trialColumns(db);
  std::string added;
  for (const auto& [name, type] : kAddedColumns)
    added += ", " + (std::find(have.begin(), have.end(), name) != have.end() ? name : "NULL AS " + name);
  db.prepare(st, std::string("SELECT ") + kFirstColumns + added + " FROM trials ORDER BY condition_id, trial_index");
  std::vector<TrialRecord> out;
  while (sqlite3_step(st.s) == SQLITE_ROW) {
    TrialRecord r;
    r.condition_id = columnText(st.s, 0);
    r.trial_index = sqlite3_column_int(st.s, 1);
    r.seed = std::stoull(columnText(st.s, 2));
    r.outcome = columnText(st.s, 3);
    r.reason = columnText(st.s, 4);
    r.failed_step = columnText(st.s, 5);
    r.peak_fingertip_force_n = columnReal(st.s, 6);
    r.peak_wrist_force_n = columnReal(st.s, 7);
    r.object_rise_m = columnReal(st.s, 8);
    r.transport_error_m = columnReal(st.s, 9);
    r.placement_error_m = columnReal(st.s, 10);
    r.placement_tilt_rad = columnReal(st.s, 11);
    r.touch_order = columnText(st.s, 12);
    r.durations_s = pairsFromJson(columnText(st.s, 13));
    r.metrics = pairsFromJson(columnText(st.s, 14));
    r.samples = pairsFromJson(columnText(st.s, 15));
    for (const json& e : json::parse(columnText(st.s, 16)))
      r.state_hashes.emplace_back(e.at(0).get<double>(), std::stoull(e.at(1).get<std::string>(), nullptr, 16));
    r.sim_time_s = columnReal(st.s, 17);
    r.wall_time_s = columnReal(st.s, 18);
    r.final_state_hash = std::stoull(columnText(st.s, 19), nullptr, 16);
    r.in_hand_rotation_rad = columnReal(st.s, 20);
    r.peak_outer_link_force_n = columnReal(st.s, 21);
    out.push_back(std::move(r));
  }
  return out;
}

std::map<std::string, std::string> readStudyTable(Database& db) {
  Database::Statement st;
  db.prepare(st, "SELECT key, value FROM study");
  std::map<std::string, std::string> out;
  while (sqlite3_step(st.s) == SQLITE_ROW) out[columnText(st.s, 0)] = columnText(st.s, 1);
  return out;
}

void writeStudyTable(Database& db, const std::map<std::string, std::string>& entries) {
  db.exec("BEGIN IMMEDIATE");
  for (const auto& [k, v] : entries) {
    Database::Statement st;
    db.prepare(st, "INSERT OR REPLACE INTO study VALUES (?1, ?2)");
    bindText(st.s, 1, k);
    bindText(st.s, 2, v);
    sqlite3_step(st.s);
  }
  db.exec("COMMIT");
}

// Every file the study's models were built from (URDFs and meshes), one "sha256  path" line
// each, sorted: what a resumed study must still be simulating.
std::string assetFingerprint(const CompiledStudy& study) {
  std::set<std::string> files;
  auto add = [&files](const std::shared_ptr<const RobotModel>& m) {
    if (!m) return;
    if (!m->source_file.empty()) files.insert(m->source_file);
    for (const Link& l : m->links)
      for (const CollisionShape& c : l.collisions)
        if (!c.source.empty()) files.insert(c.source);
  };
  add(study.robot);
  add(study.table);
  for (const auto& o : study.objects) add(o);
  std::ostringstream s;
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    s << (in ? sha256Hex(bytes.str()) : std::string("unreadable")) << "  " << f << '\n';
  }
  return s.str();
}

// "was: LINE; now: LINE" for the first line in which two texts differ ("(none)" past an end).
std::string firstDifference(const std::string& was, const std::string& now) {
  std::istringstream a(was), b(now);
  std::string la, lb;
  while (true) {
    const bool more_a = static_cast<bool>(std::getline(a, la));
    const bool more_b = static_cast<bool>(std::getline(b, lb));
    if (!more_a && !more_b) return "was and is the same text";
    if (!more_a) la = "(none)";
    if (!more_b) lb = "(none)";
    if (!more_a || !more_b || la != lb) return "was: " + la + "; now: " + lb;
  }
}

// What makes two folders' trials trials of one study, as their study tables record it.
struct StudyIdentity {
  std::string configuration_sha256;  // the descriptor, seed and trial counts (configurationText)
  std::string assets;                // assetFingerprint
  std::string materials;             // MaterialTable::canonicalText
  std::string plugins;               // pluginVersions
  std::string version = kVersion;    // GraspLab's
  std::string shard = "1/1";         // "K/N"
};

// How a folder's study table differs from `now` ("" when it does not), worded to follow "the
// folder ...". Keys a folder was written without (older GraspLab versions) are not compared; a
// folder without a shard key is a whole study.
std::string identityMismatch(const std::map<std::string, std::string>& meta, const StudyIdentity& now, bool compare_shard) {
  auto value = [&meta](const char* key) -> const std::string* {
    auto it = meta.find(key);
    return it == meta.end() ? nullptr : &it->second;
  };
  if (const std::string* v = value("configuration_sha256"); v && *v != now.configuration_sha256)
    return "holds a different study (descriptor, seed or trial counts changed)";
  if (const std::string* v = value("asset_files"); v && *v != now.assets)
    return "holds trials run before the study's asset files changed (results.sqlite's study table lists them with their sha256)";
  const std::pair<const char*, const std::string*> simulated[] = {
      {"contact_materials", &now.materials}, {"plugin_versions", &now.plugins}, {"grasplab_version", &now.version}};
  for (const auto& [key, expected] : simulated)
    if (const std::string* v = value(key); v && *v != *expected)
      return std::string("holds trials run before the study's ") + key + " changed (" + firstDifference(*v, *expected) + ")";
  if (compare_shard) {
    const std::string* v = value("shard");
    const std::string was = v ? *v : "1/1";
    if (was != now.shard)
      return (was == "1/1" ? std::string("holds the whole study") : "holds shard " + was + " of the study") + ", not " +
             (now.shard == "1/1" ? std::string("the whole study") : "shard " + now.shard);
  }
  return "";
}

// The descriptor identity: its text, plus what the command line changed.
std::string configurationText(const CompiledStudy& study, const std::vector<Condition>& conditions) {
  std::ostringstream s;
  s << study.spec.descriptor_text << "\n# effective: seed=" << study.spec.seed;
  for (const Condition& c : conditions) s << "\n# " << c.id << " trials=" << c.trials;
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// The output folder's lock.

class FolderLock {
 public:
  explicit FolderLock(const std::string& dir) {
    const std::string path = dir + "/.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(SourceLocation{path, 0, 0, ""}, "cannot create the output folder's lock file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw StudyBusyError("another grasplab run is writing " + dir + " (its lock " + path +
                           " is held); wait for it to finish or choose another --out");
    }
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the flock
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// ---------------------------------------------------------------------------------------------
// Traces.

std::string traceFileName(const Condition& c, int trial) {
  std::string name;
  for (const auto& [factor, level] : c.factors) name += (name.empty() ? "" : "_") + level;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.') ch = '-';
  return name + "_trial" + std::to_string(trial) + ".csv";
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string pluginVersions(const CompiledStudy& study) {
  json j = json::object();
  for (const auto& method : study.methods)
    for (const auto& step : method) j[step.plugin->description().name] = step.plugin->description().version;
  return j.dump();
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << text;
  }
  fs::rename(tmp, path);
}

}  // namespace

TraceCsv::TraceCsv() {
  out_ << "t,primitive,wrist_fx,wrist_fy,wrist_fz,strain_1,strain_2,strain_3,contact_1,contact_2,contact_3,"
          "hand_vx,hand_vy,hand_vz,hand_wx,hand_wy,hand_wz,finger_q_1,finger_q_2,finger_q_3,"
          "finger_target_1,finger_target_2,finger_target_3,reached_1,reached_2,reached_3,stuck_1,stuck_2,stuck_3,"
          "broken_away_1,broken_away_2,broken_away_3,"
          "palm_height,object_x,object_y,object_z,object_qx,object_qy,object_qz,object_qw,object_elevation_deg,"
          "finger_motor_1,finger_motor_2,finger_motor_3,"
          "palm_x,palm_y,palm_z,palm_qx,palm_qy,palm_qz,palm_qw,palm_tilt_deg,finger_force_1,finger_force_2,finger_force_3,"
          "solver_iterations,solver_rows,finger_object_force_1,finger_object_force_2,finger_object_force_3,"
          "finger_outer_force_1,finger_outer_force_2,finger_outer_force_3,palm_force\n";
  out_ << std::setprecision(6);
}

void TraceCsv::add(const TraceRow& r) {
  out_ << r.t << ',' << r.primitive;
  for (double v : r.wrist_force) out_ << ',' << v;
  for (int v : r.strain) out_ << ',' << v;
  for (int v : r.contact) out_ << ',' << v;
  for (double v : r.hand_v) out_ << ',' << v;
  for (double v : r.hand_w) out_ << ',' << v;
  for (double v : r.finger_q) out_ << ',' << v;
  for (double v : r.finger_target) out_ << ',' << v;
  for (int v : r.finger_reached) out_ << ',' << v;
  for (int v : r.finger_stuck) out_ << ',' << v;
  for (int v : r.finger_broken_away) out_ << ',' << v;
  out_ << ',' << r.palm_height << ',' << r.object_x << ',' << r.object_y << ',' << r.object_z;
  for (double v : r.object_q) out_ << ',' << v;
  out_ << ',' << r.object_elevation_deg;
  for (double v : r.finger_motor) out_ << ',' << v;
  for (double v : r.palm_position) out_ << ',' << v;
  for (double v : r.palm_q) out_ << ',' << v;
  out_ << ',' << r.palm_tilt_deg;
  for (double v : r.finger_force) out_ << ',' << v;
  out_ << ',' << r.solver_iterations << ',' << r.solver_rows;
  for (double v : r.finger_object_force) out_ << ',' << v;
  for (double v : r.finger_outer_force) out_ << ',' << v;
  out_ << ',' << r.palm_force;
  out_ << '\n';
}

void CsvText::write(const std::string& path) const { writeFileAtomically(path, out_.str()); }

TraceContactsCsv::TraceContactsCsv() {
  out_ << "t,primitive,body_a,link_a,body_b,link_b,x,y,z,normal_x,normal_y,normal_z,a_link_x,a_link_y,a_link_z,"
          "b_link_x,b_link_y,b_link_z,distance_m,normal_force_n\n";
  out_ << std::setprecision(6);
}

void TraceContactsCsv::add(const TraceRow& r) {
  if (!r.contacts) return;
  for (const TraceContact& c : r.contacts()) {
    out_ << r.t << ',' << r.primitive << ',' << c.body_a << ',' << c.link_a << ',' << c.body_b << ',' << c.link_b;
    for (double v : c.position_world) out_ << ',' << v;
    for (double v : c.normal_on_b) out_ << ',' << v;
    for (double v : c.point_on_a_in_link) out_ << ',' << v;
    for (double v : c.point_on_b_in_link) out_ << ',' << v;
    out_ << ',' << c.distance_m << ',' << c.normal_force_n << '\n';
  }
}

std::array<double, 2> wilsonInterval(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string reasonPattern(const std::string& reason) {
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  auto wordChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::string out;
  std::size_t i = 0;
  while (i < reason.size()) {
    const char c = reason[i];
    // Not inside a name: "wam_j1", "e10", "rest-1" keep their digits.
    const bool in_name = i > 0 && (wordChar(reason[i - 1]) || (reason[i - 1] == '-' && i > 1 && wordChar(reason[i - 2])));
    const bool starts = (digit(c) || (c == '.' && i + 1 < reason.size() && digit(reason[i + 1]))) && !in_name;
    if (!starts) {
      // A name's digits stay whole ("v1.2" is not "v1.#").
      const bool name_digits = digit(c) && in_name;
      do out += reason[i++];
      while (name_digits && i < reason.size() && (digit(reason[i]) || (reason[i] == '.' && i + 1 < reason.size() && digit(reason[i + 1]))));
      continue;
    }
    if (!out.empty() && out.back() == '-' && (out.size() < 2 || !wordChar(out[out.size() - 2]))) out.pop_back();  // a sign
    while (i < reason.size() && (digit(reason[i]) || reason[i] == '.')) ++i;
    if (i + 1 < reason.size() && (reason[i] == 'e' || reason[i] == 'E') &&
        (digit(reason[i + 1]) || ((reason[i + 1] == '-' || reason[i + 1] == '+') && i + 2 < reason.size() && digit(reason[i + 2])))) {
      i += 2;
      while (i < reason.size() && digit(reason[i])) ++i;
    }
    out += '#';
  }
  return out;
}

StudySummary summarize(const CompiledStudy& study, const std::vector<TrialRecord>& records) {
  StudySummary s;
  s.study = study.spec.name;
  s.seed = study.spec.seed;
  s.descriptor_sha256 = sha256Hex(study.spec.descriptor_text);
  s.complete = true;
  for (const Condition& c : expandConditions(study)) {
    ConditionSummary cs;
    cs.condition = c;
    std::vector<double> forces, outer_forces, turns_deg;
    for (const TrialRecord& r : records) {
      if (r.condition_id != c.id || r.trial_index >= c.trials) continue;
      ++cs.trials;
      if (r.outcome == "success") ++cs.successes;
      else ++cs.failures[r.outcome];
      forces.push_back(r.peak_fingertip_force_n);
      if (std::isfinite(r.peak_outer_link_force_n)) outer_forces.push_back(r.peak_outer_link_force_n);
      if (std::isfinite(r.in_hand_rotation_rad)) turns_deg.push_back(r.in_hand_rotation_rad * 180.0 / M_PI);
      cs.outcomes.push_back(TrialOutcome{r.trial_index, r.seed, r.outcome == "success"});
    }
    std::sort(cs.outcomes.begin(), cs.outcomes.end(), [](const TrialOutcome& a, const TrialOutcome& b) { return a.trial < b.trial; });
    if (cs.trials < c.trials) s.complete = false;
    cs.success_rate = cs.trials ? static_cast<double>(cs.successes) / cs.trials : 0.0;
    cs.ci95 = wilsonInterval(cs.successes, cs.trials);
    cs.peak_fingertip_force_median_n = median(forces);
    cs.peak_fingertip_force_max_n = forces.empty() ? NAN : *std::max_element(forces.begin(), forces.end());
    cs.peak_outer_link_force_median_n = median(outer_forces);
    cs.peak_outer_link_force_max_n = outer_forces.empty() ? NAN : *std::max_element(outer_forces.begin(), outer_forces.end());
    cs.in_hand_rotation_trials = static_cast<int>(turns_deg.size());
    cs.in_hand_rotation_median_deg = median(turns_deg);
    s.conditions.push_back(std::move(cs));
  }
  // Failure reasons: groups met in condition order, trial order within (the example is the
  // first), then the most frequent first; the same however the rows were stored.
  std::map<std::string, std::size_t> condition_order;
  for (const ConditionSummary& c : s.conditions) condition_order.emplace(c.condition.id, condition_order.size());
  std::vector<std::tuple<std::size_t, int, const TrialRecord*>> failed;  // condition index, trial, row
  for (const TrialRecord& r : records) {
    auto it = condition_order.find(r.condition_id);
    if (r.outcome != "success" && it != condition_order.end() && r.trial_index < s.conditions[it->second].condition.trials)
      failed.emplace_back(it->second, r.trial_index, &r);
  }
  std::sort(failed.begin(), failed.end());
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> group;
  for (const auto& [condition, trial, r] : failed) {
    const std::string pattern = reasonPattern(r->reason);
    auto [it, added] = group.emplace(std::make_tuple(r->outcome, r->failed_step, pattern), s.failure_reasons.size());
    if (added) s.failure_reasons.push_back(FailureReason{r->outcome, r->failed_step, pattern, 0, r->condition_id, r->trial_index, r->reason});
    ++s.failure_reasons[it->second].trials;
  }
  std::stable_sort(s.failure_reasons.begin(), s.failure_reasons.end(),
                   [](const FailureReason& a, const FailureReason& b) { return a.trials > b.trials; });
  return s;
}

std::string failureReasonsText(const StudySummary& summary, std::size_t lines) {
  if (summary.failure_reasons.empty()) return "";
  std::ostringstream o;
  o << "failures by reason (numbers as #; trials.csv has every trial's):\n";
  const std::size_t shown = std::min(lines, summary.failure_reasons.size());
  for (std::size_t k = 0; k < shown; ++k) {
    const FailureReason& f = summary.failure_reasons[k];
    o << "  " << f.trials << " x " << f.outcome << (f.failed_step.empty() ? "" : " in " + f.failed_step) << ": "
      << (f.pattern.empty() ? "(no reason given)" : f.pattern) << "\n      e.g. " << f.example_condition << " trial " << f.example_trial;
    if (f.example_reason != f.pattern) o << ": " << f.example_reason;
    o << "\n";
  }
  if (shown < summary.failure_reasons.size())
    o << "  ... " << summary.failure_reasons.size() - shown << " more in summary.json (failure_reasons)\n";
  return o.str();
}

std::string summaryJson(const StudySummary& summary) {
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["study"] = summary.study;
  j["seed"] = summary.seed;
  j["descriptor_sha256"] = summary.descriptor_sha256;
  j["complete"] = summary.complete;
  if (!summary.shard.empty()) j["shard"] = summary.shard;
  j["grasplab_version"] = kVersion;
  j["conditions"] = json::array();
  for (const ConditionSummary& c : summary.conditions) {
    json f = json::object();
    for (const auto& [k, v] : c.condition.factors) f[k] = v;
    json failures = json::object();
    for (const auto& [k, v] : c.failures) failures[k] = v;
    // Seeds as decimal strings: 64-bit integers do not survive every JSON reader (JavaScript).
    json outcomes = json::array();
    for (const TrialOutcome& o : c.outcomes) outcomes.push_back({{"trial", o.trial}, {"seed", std::to_string(o.seed)}, {"success", o.success}});
    j["conditions"].push_back({{"id", c.condition.id},
                               {"factors", f},
                               {"trials", c.trials},
                               {"planned_trials", c.condition.trials},
                               {"successes", c.successes},
                               {"success_rate", c.success_rate},
                               {"ci95", {c.ci95[0], c.ci95[1]}},
                               {"failures", failures},
                               {"peak_fingertip_force_n", {{"median", number(c.peak_fingertip_force_median_n)},
                                                           {"max", number(c.peak_fingertip_force_max_n)}}},
                               {"peak_outer_link_force_n", {{"median", number(c.peak_outer_link_force_median_n)},
                                                            {"max", number(c.peak_outer_link_force_max_n)}}},
                               {"in_hand_rotation_deg", {{"median", number(c.in_hand_rotation_median_deg)}, {"trials", c.in_hand_rotation_trials}}},
                               {"outcomes", outcomes}});
  }
  j["failure_reasons"] = json::array();
  for (const FailureReason& f : summary.failure_reasons)
    j["failure_reasons"].push_back({{"outcome", f.outcome},
                                    {"failed_step", f.failed_step},
                                    {"pattern", f.pattern},
                                    {"trials", f.trials},
                                    {"example", {{"condition", f.example_condition}, {"trial", f.example_trial}, {"reason", f.example_reason}}}});
  return j.dump(2) + "\n";
}

std::string summaryTable(const StudySummary& summary) {
  std::vector<const detail::FactorLevels*> lists;
  for (const auto& c : summary.conditions) lists.push_back(&c.condition.factors);
  const std::vector<std::string> shown = detail::varyingFactors(lists);  // only factors that vary
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header = shown;
  header.insert(header.end(), {"trials", "success", "95% CI", "peak finger force (median/max N)", "outer link (median/max N)", "turn in hand (median deg)", "failures"});
  rows.push_back(header);
  // "median / max" to 0.1 N, "-" without trials that recorded it.
  auto medianMax = [](double median_n, double max_n) {
    if (!std::isfinite(median_n)) return std::string("-");
    std::ostringstream o;
    o << std::fixed << std::setprecision(1) << median_n << " / " << max_n;
    return o.str();
  };
  for (const auto& c : summary.conditions) {
    std::vector<std::string> row;
    for (const auto& name : shown) row.push_back(detail::levelOf(c.condition.factors, name));
    row.push_back(std::to_string(c.trials) + (c.trials < c.condition.trials ? "/" + std::to_string(c.condition.trials) : ""));
    std::ostringstream turn;
    if (c.in_hand_rotation_trials > 0) turn << std::fixed << std::setprecision(1) << c.in_hand_rotation_median_deg;
    else turn << "-";
    row.insert(row.end(), {detail::percent(c.success_rate), detail::percentInterval(c.ci95),
                            medianMax(c.peak_fingertip_force_median_n, c.peak_fingertip_force_max_n),
                            medianMax(c.peak_outer_link_force_median_n, c.peak_outer_link_force_max_n), turn.str(), detail::failureList(c.failures)});
    rows.push_back(row);
  }
  return detail::alignedTable(rows);
}

std::string trialsCsv(const CompiledStudy& study, const std::vector<TrialRecord>& records) {
  std::map<std::string, Condition> by_id;
  for (const Condition& c : expandConditions(study)) by_id[c.id] = c;
  std::ostringstream s;
  s << std::setprecision(9);
  s << "condition,object,preshape,perception,method,trial,seed,outcome,failed_step,reason,peak_fingertip_force_n,"
       "peak_wrist_force_n,object_rise_m,transport_error_m,placement_error_m,placement_tilt_deg,in_hand_rotation_deg,touch_order,"
       "sim_time_s,wall_time_s,final_state_hash,peak_outer_link_force_n\n";
  auto quoted = [](const std::string& t) {
    std::string q = "\"";
    for (char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  auto num = [](double v) {
    std::ostringstream o;
    o << std::setprecision(9);
    if (std::isfinite(v)) o << v;
    return o.str();
  };
  for (const TrialRecord& r : records) {
    s << quoted(r.condition_id);
    auto it = by_id.find(r.condition_id);
    for (int f = 0; f < 4; ++f) s << ',' << (it != by_id.end() ? it->second.factors[static_cast<std::size_t>(f)].second : "");
    s << ',' << r.trial_index << ',' << r.seed << ',' << r.outcome << ',' << r.failed_step << ',' << quoted(r.reason) << ','
      << num(r.peak_fingertip_force_n) << ',' << num(r.peak_wrist_force_n) << ',' << num(r.object_rise_m) << ','
      << num(r.transport_error_m) << ',' << num(r.placement_error_m) << ',' << num(r.placement_tilt_rad * 180.0 / M_PI) << ','
      << num(r.in_hand_rotation_rad * 180.0 / M_PI) << ',' << quoted(r.touch_order) << ',' << num(r.sim_time_s) << ',' << num(r.wall_time_s) << ',' << hex64(r.final_state_hash) << ','
      << num(r.peak_outer_link_force_n) << "\n";
  }
  return s.str();
}

std::vector<TrialRecord> readTrialRecords(const std::string& out_dir) {
  const std::string path = out_dir + "/results.sqlite";
  if (!fs::exists(path)) throw InputError(SourceLocation{path, 0, 0, ""}, "no results database here");
  Database db(path);
  return readRows(db);
}

StudyResult runStudy(const CompiledStudy& study, const StudyOptions& options) {
  StudyResult result;
  result.out_dir = options.out_dir.empty() ? "results/" + study.spec.name : options.out_dir;
  const std::string& dir = result.out_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(SourceLocation{dir, 0, 0, ""}, "cannot create the output folder: " + ec.message());
  FolderLock lock(dir);
  const std::vector<Condition> conditions = expandConditions(study);
  const std::string config = configurationText(study, conditions);
  const std::string config_sha = sha256Hex(config);
  const std::string assets = assetFingerprint(study);
  if (options.shard_count < 1 || options.shard_index < 0 || options.shard_index >= options.shard_count)
    throw InputError(SourceLocation{dir, 0, 0, "shard"}, "shard " + std::to_string(options.shard_index) + " of " +
                                                             std::to_string(options.shard_count) + " does not exist (0 <= K < N)");
  if (options.shard_count > 1 && !options.merge_from.empty())
    throw InputError(SourceLocation{dir, 0, 0, "shard"}, "a shard's folder takes no other folders' trials; merge the shards into a folder of the whole study");
  StudyIdentity identity;
  identity.configuration_sha256 = config_sha;
  identity.assets = assets;
  identity.materials = study.materials.canonicalText();
  identity.plugins = pluginVersions(study);
  identity.shard = std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count);

  const std::string db_path = dir + "/results.sqlite";
  const bool existed = fs::exists(db_path);
  Database db(db_path);
  db.exec("PRAGMA journal_mode=WAL");
  db.exec("PRAGMA synchronous=FULL");
  db.exec(kSchema);
  addMissingColumns(db);
  std::map<std::string, std::string> meta = readStudyTable(db);
  std::vector<TrialRecord> previous = readRows(db);
  if (existed && (!previous.empty() || !meta.empty())) {
    if (!options.resume)
      throw InputError(SourceLocation{dir, 0, 0, ""},
                       "the output folder already holds results (" + std::to_string(previous.size()) +
                           " trials); pass --resume to finish that study, or choose another --out");
    const std::string mismatch = identityMismatch(meta, identity, true);
    if (!mismatch.empty())
      throw InputError(SourceLocation{dir, 0, 0, ""},
                       "the output folder " + mismatch + "; --resume continues only the same study" +
                           (identity.shard == "1/1" ? "" : " and shard") + "; choose another --out");
  }
  // Every folder is checked before any is taken, and all are taken in one transaction: a refused
  // merge leaves the output folder as it was.
  std::vector<std::unique_ptr<Database>> sources;
  for (const std::string& source : options.merge_from) {
    const std::string source_db = source + "/results.sqlite";
    std::error_code same_ec;
    if (fs::exists(source) && fs::equivalent(source, dir, same_ec))
      throw InputError(SourceLocation{source, 0, 0, ""}, "is the output folder itself");
    if (!fs::exists(source_db)) throw InputError(SourceLocation{source_db, 0, 0, ""}, "no results database here (a study's output folder has one)");
    sources.push_back(std::make_unique<Database>(source_db));
    const std::map<std::string, std::string> source_meta = readStudyTable(*sources.back());
    if (!source_meta.count("configuration_sha256"))
      throw InputError(SourceLocation{source_db, 0, 0, ""}, "holds no study (its study table is empty)");
    const std::string mismatch = identityMismatch(source_meta, identity, false);
    if (!mismatch.empty()) throw InputError(SourceLocation{source, 0, 0, ""}, "cannot be merged: the folder " + mismatch);
  }
  writeStudyTable(db, {{"study", study.spec.name},
                       {"seed", std::to_string(study.spec.seed)},
                       {"descriptor", study.spec.descriptor_text},
                       {"descriptor_file", study.spec.source_file},
                       {"descriptor_sha256", sha256Hex(study.spec.descriptor_text)},
                       {"configuration_sha256", config_sha},
                       {"asset_files", assets},
                       {"contact_materials", identity.materials},
                       {"grasplab_version", kVersion},
                       {"plugin_versions", identity.plugins},
                       {"shard", identity.shard}});

  // Finished trials of the same study from other folders (shards, killed runs).
  std::map<std::pair<std::string, int>, std::uint64_t> have;  // (condition, trial) -> final state hash
  for (const TrialRecord& r : previous) have[{r.condition_id, r.trial_index}] = r.final_state_hash;
  if (!sources.empty()) {
    db.exec("BEGIN IMMEDIATE");
    try {
      for (std::size_t k = 0; k < sources.size(); ++k) {
        const std::string& source = options.merge_from[k];
        for (const TrialRecord& r : readRows(*sources[k])) {
          auto [it, added] = have.emplace(std::make_pair(r.condition_id, r.trial_index), r.final_state_hash);
          if (!added) {
            if (it->second != r.final_state_hash)
              throw InputError(SourceLocation{source, 0, 0, ""},
                               "trial " + std::to_string(r.trial_index) + " of " + r.condition_id + " ended in state " + hex64(r.final_state_hash) +
                                   " here and in " + hex64(it->second) + " in a folder taken before; the same trial of the same study must end the same");
            continue;
          }
          insertTrial(db, r);
          previous.push_back(r);
          ++result.trials_merged;
        }
      }
      db.exec("COMMIT");
    } catch (...) {
      db.exec("ROLLBACK");
      throw;
    }
    // The folders' traces (one file per traced trial), those the output folder lacks.
    for (const std::string& source : options.merge_from) {
      const fs::path traces = fs::path(source) / "traces";
      if (!fs::is_directory(traces)) continue;
      fs::create_directories(dir + "/traces", ec);
      for (const fs::directory_entry& file : fs::directory_iterator(traces, ec))
        fs::copy_file(file.path(), fs::path(dir) / "traces" / file.path().filename(), fs::copy_options::skip_existing, ec);
    }
  }

  // The work: every (condition, trial) without a row.
  std::set<std::pair<std::string, int>> done;
  for (const TrialRecord& r : previous) done.insert({r.condition_id, r.trial_index});
  struct Job {
    const Condition* condition;
    int trial;
  };
  std::vector<Job> jobs;
  StudyProgress progress;
  long long number = -1;  // the trial's number in the whole study, for the shard
  for (const Condition& c : conditions)
    for (int t = 0; t < c.trials; ++t) {
      if (++number % options.shard_count != options.shard_index) continue;
      ++progress.total;
      if (done.count({c.id, t})) {
        ++progress.done;
        ++progress.resumed;
      } else {
        jobs.push_back({&c, t});
      }
    }
  for (const TrialRecord& r : previous)
    if (r.outcome == "success") ++progress.successes;
  result.trials_resumed = progress.resumed - result.trials_merged;
  if (options.trace_trials != 0) fs::create_directories(dir + "/traces", ec);

  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    while (true) {
      if (options.stop && options.stop->load()) return;
      {
        std::lock_guard<std::mutex> guard(mutex);
        if (failure) return;
      }
      const std::size_t k = next.fetch_add(1);
      if (k >= jobs.size()) return;
      const Job& job = jobs[k];
      const bool traced = options.trace_trials < 0 || job.trial < options.trace_trials;
      TraceCsv buffer;
      // runTrial ends a plugin's or the simulation's failure as that trial's outcome.
      const TrialRecord rec = runTrial(study, *job.condition, job.trial, traced ? TraceSink([&buffer](const TraceRow& r) { buffer.add(r); }) : TraceSink{});
      try {
        if (traced) buffer.write(dir + "/traces/" + traceFileName(*job.condition, job.trial));
        std::lock_guard<std::mutex> guard(mutex);
        insertTrial(db, rec);
        ++progress.done;
        ++result.trials_run;
        if (rec.outcome == "success") ++progress.successes;
        progress.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const int run = progress.done - progress.resumed;
        progress.eta_s = run > 0 ? progress.elapsed_s / run * (progress.total - progress.done) : -1.0;
        if (options.progress) options.progress(progress);
      } catch (...) {
        std::lock_guard<std::mutex> guard(mutex);
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  const int threads = std::max(1, std::min<int>(options.jobs, static_cast<int>(std::max<std::size_t>(1, jobs.size()))));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  const std::vector<TrialRecord> records = readRows(db);
  result.summary = summarize(study, records);
  if (options.shard_count > 1) result.summary.shard = identity.shard;
  result.interrupted = progress.done < progress.total;
  writeFileAtomically(dir + "/summary.json", summaryJson(result.summary));
  writeFileAtomically(dir + "/trials.csv", trialsCsv(study, records));
  return result;
}

}  // namespace grasplab
