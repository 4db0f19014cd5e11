# Sources of the solid module (octree approximation of polyhedral solids).
list(APPEND MESHLOD_SOURCES
)
