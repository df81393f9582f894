sightline_add_stage(planner SOURCES view_planner.cpp
                    PUBLIC_DEPS sightline_viewpoints sightline_cover)
if(TARGET sightline_baselines)
  target_link_libraries(sightline_planner PRIVATE sightline_baselines)
  target_compile_definitions(sightline_planner PRIVATE SIGHTLINE_HAVE_BASELINES=1)
endif()
