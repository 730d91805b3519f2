flue_test(flue_vtk_tests vtk_mesh_test.cc)
target_link_libraries(flue_vtk_tests PRIVATE flue_vtk)
