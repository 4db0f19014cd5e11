# Benchmarks (MESHLOD_BUILD_BENCH=ON, Release). Each target: meshlod_add_bench(NAME SOURCES ... [LIBS ...]).
find_package(benchmark REQUIRED)

# meshlod_add_bench(name SOURCES a.cpp ... [LIBS peer::lib ...]): one Google Benchmark executable.
function(meshlod_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE meshlod::meshlod benchmark::benchmark ${ARG_LIBS} meshlod_warnings)
endfunction()

# io: meshlod's readers and writers against assimp on multi-million-triangle files.
find_package(assimp REQUIRED)
meshlod_add_bench(meshlod_bench_io SOURCES io_bench.cpp LIBS assimp::assimp)

# metrics: BVH closest-point queries and compare() throughput; compare_tool drives bench/compare_vs_meshlab.sh.
# Embree's point query is the peer when libembree-dev is installed (without it, meshlod alone).
find_package(embree 3 CONFIG QUIET)
if(TARGET embree)
  meshlod_add_bench(meshlod_bench_metrics SOURCES metrics_bench.cpp LIBS embree)
  target_compile_definitions(meshlod_bench_metrics PRIVATE MESHLOD_HAVE_EMBREE=1)
else()
  meshlod_add_bench(meshlod_bench_metrics SOURCES metrics_bench.cpp)
endif()
add_executable(meshlod_compare_tool compare_tool.cpp)
target_link_libraries(meshlod_compare_tool PRIVATE meshlod::meshlod meshlod_warnings)

# simplify: meshlod qem/halfedge against meshopt_simplify, CGAL edge_collapse (GH, LT), OpenMesh's decimater and
# Open3D's quadric decimation (when libopen3d-dev is installed), time and heap high-water mark beside error.
find_package(meshoptimizer REQUIRED)
find_package(CGAL REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(Open3D CONFIG QUIET)
add_executable(meshlod_bench_simplify simplify_bench.cpp heap_high_water.cpp)
target_link_libraries(meshlod_bench_simplify PRIVATE meshlod::meshlod meshoptimizer::meshoptimizer CGAL::CGAL
                                                     OpenMeshCore OpenMeshTools meshlod_warnings)
if(TARGET Open3D::Open3D)
  target_link_libraries(meshlod_bench_simplify PRIVATE Open3D::Open3D)
  target_compile_definitions(meshlod_bench_simplify PRIVATE MESHLOD_HAVE_OPEN3D=1)
endif()

# terrain: greedy Delaunay insertion and RTIN on the shared tile (peers: bench/terrain_peers.sh).
meshlod_add_bench(meshlod_bench_terrain SOURCES terrain_bench.cpp)
target_compile_definitions(meshlod_bench_terrain PRIVATE
  MESHLOD_TERRAIN_TILE="${PROJECT_SOURCE_DIR}/../shared/data/terrain/bayhills-14-2625-6369.png")

# attributes: qem and halfedge with attribute quadrics (normal, colour weights) against their weight-0 runs.
meshlod_add_bench(meshlod_bench_attributes SOURCES attribute_bench.cpp)

# cluster: meshlod's vertex clustering against meshopt_simplifySloppy, time beside target accuracy and error.
meshlod_add_bench(meshlod_bench_cluster SOURCES cluster_bench.cpp LIBS meshoptimizer::meshoptimizer)

# multires: .pm bits per vertex and refinement rate beside OpenMesh-mkbalancedpm (run in the same process).
meshlod_add_bench(meshlod_bench_multires SOURCES multires_bench.cpp)
# MAPS: verifying an adaptive remesh by the certificate against the full compare(), interleaved in one process.
add_executable(meshlod_bench_maps_verify maps_verify_bench.cpp)
target_link_libraries(meshlod_bench_maps_verify PRIVATE meshlod::meshlod meshlod_warnings)
# multi-triangulation: build vs plain simplify, .mt bytes vs PLY, extraction rate of a ~1 M-triangle cut.
meshlod_add_bench(meshlod_bench_mt SOURCES mt_bench.cpp)

# kd-tree: meshlod's KdTree (ICP's nearest-neighbour search) against nanoflann (header-only, libnanoflann-dev).
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp)
if(NANOFLANN_INCLUDE_DIR)
  meshlod_add_bench(meshlod_bench_kd_tree SOURCES kd_tree_bench.cpp)
  target_include_directories(meshlod_bench_kd_tree SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
endif()

# geometry (issue 5): each beside its peers in the same process. subdivision: OpenMesh's LoopT and CGAL's
# Loop_subdivision; smoothing: OpenMesh's JacobiLaplaceSmootherT; icp: Open3D's RegistrationICP when libopen3d-dev is
# installed (without it, meshlod alone).
find_package(OpenMesh CONFIG REQUIRED)
meshlod_add_bench(meshlod_bench_subdivision SOURCES subdivision_bench.cpp LIBS OpenMeshCore OpenMeshTools CGAL::CGAL)
meshlod_add_bench(meshlod_bench_smoothing SOURCES smoothing_bench.cpp LIBS OpenMeshCore OpenMeshTools)
find_package(Open3D CONFIG QUIET)
if(TARGET Open3D::Open3D)
  meshlod_add_bench(meshlod_bench_icp SOURCES icp_bench.cpp LIBS Open3D::Open3D)
  target_compile_definitions(meshlod_bench_icp PRIVATE MESHLOD_HAVE_OPEN3D=1)
else()
  meshlod_add_bench(meshlod_bench_icp SOURCES icp_bench.cpp)
endif()

# solid (issue 8): meshlod's octree reconstructions beside OpenVDB's level-set meshing (meshToLevelSet, volumeToMesh)
# at the same resolutions, when libopenvdb-dev is installed (without it, no target).
find_library(OPENVDB_LIBRARY openvdb)
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
if(OPENVDB_LIBRARY AND OPENVDB_INCLUDE_DIR)
  find_package(TBB REQUIRED)
  add_executable(meshlod_bench_solid solid_bench.cpp)
  target_include_directories(meshlod_bench_solid SYSTEM PRIVATE ${OPENVDB_INCLUDE_DIR})
  target_link_libraries(meshlod_bench_solid PRIVATE meshlod::meshlod ${OPENVDB_LIBRARY} TBB::tbb meshlod_warnings)
endif()

# pm peers (issue 4): meshlod's .pm beside OpenMesh's .pm (OpenMesh-mkbalancedpm, refined with vertex_split like
# ProgViewer) and Draco at 14 bits, in one process, when libdraco-dev is installed (without it, no target).
find_package(draco CONFIG QUIET)
if(TARGET draco::draco)
  meshlod_add_bench(meshlod_bench_pm_peers SOURCES pm_peers_bench.cpp LIBS OpenMeshCore draco::draco)
endif()
