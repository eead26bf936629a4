# Dependencies run one way, down the pipeline (STYLE.md): a module links only those listed before it.
add_subdirectory(core)
add_subdirectory(body)
add_subdirectory(capture)
add_subdirectory(motion)
add_subdirectory(raster)
add_subdirectory(synth)
add_subdirectory(viz)
add_subdirectory(pipeline)
