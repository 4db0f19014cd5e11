# Sources of the maps module (MAPS parameterization and remeshing).
list(APPEND MESHLOD_SOURCES
)
