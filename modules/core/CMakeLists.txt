mmt_add_module(NAME core
  SOURCES src/parallel.cc src/rotation.cc src/error.cc src/text.cc src/atomic_file.cc src/progress.cc src/report.cc src/version.cc src/units.cc src/resume.cc src/file_lock.cc
  PRIVATE_DEPS nlohmann_json::nlohmann_json Threads::Threads)
# Only version.cc sees the git description, so a new commit recompiles one file.
set_source_files_properties(src/version.cc PROPERTIES COMPILE_DEFINITIONS
  "MMT_VERSION=\"${PROJECT_VERSION}\";MMT_GIT_DESCRIBE=\"${MMT_GIT_DESCRIBE}\"")
