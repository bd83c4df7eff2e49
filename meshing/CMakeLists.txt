# CGAL stays in region_mesher_cgal.cpp: it takes ~30 s and ~2 GB to compile.
# orientation_components_cgal.cpp is the repair's only CGAL file (orientation_repair.h).
add_library(radsim_meshing mesher.cpp region_mesher_cgal.cpp adaptive_refine.cpp
  orientation_repair.cpp orientation_components_cgal.cpp)
target_link_libraries(radsim_meshing PUBLIC radsim_core PRIVATE radsim_warnings)
target_link_libraries(radsim_meshing PRIVATE CGAL::CGAL)
target_link_libraries(radsim_meshing PRIVATE OpenMeshCore TBB::tbb)
