# flue_vtk: io::Mesh and VTK (decimation, .vtp files). VTK's headers stay in
# this one translation unit; what links it gets VTK's libraries, nothing else.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore IOXML)
add_library(flue_vtk vtk_mesh.cc)
target_include_directories(flue_vtk PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_vtk PUBLIC flue_io PRIVATE flue_warnings ${VTK_LIBRARIES})
