# Primitive plugins: one folder per plugin (plugins/<name>/), each a shared library.
# The plugin interface and the primitives arrive with the primitives issue.
