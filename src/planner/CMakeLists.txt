sightline_add_stage(planner SOURCES view_planner.cpp view_selection.cpp cell_plan.cpp
                    PUBLIC_DEPS sightline_viewpoints sightline_cover sightline_tour sightline_robot sightline_motion
                    PRIVATE_DEPS fmt::fmt)
# view_planner.hpp names BaselineOptions (a plain struct): the baselines' headers are public
# even when the VTK baselines are not built.
sightline_include_root(baselines baselines_root)
target_include_directories(sightline_planner PUBLIC ${baselines_root})
if(TARGET sightline_baselines)
  target_link_libraries(sightline_planner PRIVATE sightline_baselines)
  target_compile_definitions(sightline_planner PRIVATE SIGHTLINE_HAVE_BASELINES=1)
endif()
