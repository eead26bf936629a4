add_subdirectory(mmt)
