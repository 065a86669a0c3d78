# The OpenMesh peer of the simplify-table experiment (DecimaterT + ModQuadricT), built with the
# project's build type (Release by default: OpenMesh's decimater is ~5x slower unoptimised).
add_executable(simplify-peer-openmesh openmesh_decimater.cpp)
target_link_libraries(simplify-peer-openmesh PRIVATE OpenMeshCore OpenMeshTools)
