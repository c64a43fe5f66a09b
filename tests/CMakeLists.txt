add_subdirectory(ffi)
