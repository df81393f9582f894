if(SIGHTLINE_BUILD_BASELINES)
  sightline_add_stage(baselines SOURCES baselines.cpp decimate_vtk.cpp
                      PUBLIC_DEPS sightline_mesh sightline_sensor sightline_sampling
                      PRIVATE_DEPS nanoflann::nanoflann TBB::tbb ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS sightline_baselines MODULES ${VTK_LIBRARIES})
endif()
