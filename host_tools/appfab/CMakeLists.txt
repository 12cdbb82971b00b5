# The appfab executable: main.cpp plus one cmd_<noun>.cpp per subcommand noun. The noun files
# register themselves (cli.h), so they are compiled straight into the executable.
# Append-only: one block per noun.
add_executable(appfab main.cpp outputs.cpp numbers.cpp cmd_version.cpp)
appfab_target_defaults(appfab)
target_link_libraries(appfab PRIVATE appfab::core appfab::io CLI11::CLI11 nlohmann_json::nlohmann_json)

# dilution (recipe)
target_sources(appfab PRIVATE cmd_dilution.cpp)
target_link_libraries(appfab PRIVATE appfab::recipe)

# device
target_sources(appfab PRIVATE cmd_device.cpp)
target_link_libraries(appfab PRIVATE appfab::device)
add_dependencies(appfab appfab_fw_sim)

# optics
target_sources(appfab PRIVATE cmd_optics.cpp)
target_link_libraries(appfab PRIVATE appfab::optics)

# fit, recipe, bench
target_sources(appfab PRIVATE cmd_fit.cpp cmd_recipe.cpp cmd_bench.cpp)
target_link_libraries(appfab PRIVATE appfab::fit)

# cam (spec §4.5, geometry/cam/README.md): toolpaths for the mill.
target_sources(appfab PRIVATE cmd_cam.cpp)
target_link_libraries(appfab PRIVATE appfab::cam)

# capture, calibrate, measure
target_sources(appfab PRIVATE cmd_capture.cpp cmd_measure.cpp)
target_link_libraries(appfab PRIVATE appfab::calibration)

# appfab device list, and the usb:/hid: schemes for every device command (sdk/usb, firmware/usb/README.md).
target_sources(appfab PRIVATE cmd_device_usb.cpp)
target_link_libraries(appfab PRIVATE appfab::usb_link)

# lens (spec §4.3, docs/lens.md): steganographic lens design and simulation.
target_sources(appfab PRIVATE cmd_lens.cpp)
target_link_libraries(appfab PRIVATE appfab::lens appfab::mesh)
# lens universal (spec §4.4, docs/lens.md): universal lenses and their computed sources.
target_sources(appfab PRIVATE cmd_lens_universal.cpp)

# color: CIELAB/sRGB of a measurement or a recipe, swatches and spectra, ΔE.
target_sources(appfab PRIVATE cmd_color.cpp)
target_link_libraries(appfab PRIVATE appfab::color appfab::recipe appfab::camera)

# recipe --perceptual, bench perceptual (spec §3.10).
target_sources(appfab PRIVATE cmd_perceptual.cpp)
target_link_libraries(appfab PRIVATE appfab::perceptual)

# glog (Ceres' logger): main() keeps it quiet below FATAL; the fitters report failures as appfab::Error.
target_link_libraries(appfab PRIVATE glog::glog)

# export mitsuba3|pbrt-v4 (sdk/scene, docs/export.md): a material as a renderer's scene.
target_sources(appfab PRIVATE cmd_export.cpp)
target_link_libraries(appfab PRIVATE appfab::scene appfab::mesh)
# editor (spec §3.7, docs/editor.md): the appearance editor's web page and its server.
target_sources(appfab PRIVATE cmd_editor.cpp)
target_link_libraries(appfab PRIVATE appfab::editor_server)
# --mpi on optics mc, optics table build and bench validate (docs/mpi.md), when MPI was found.
if(TARGET appfab::mpi)
  target_sources(appfab PRIVATE cmd_mpi.cpp)
  target_link_libraries(appfab PRIVATE appfab::mpi)
endif()
# granular (spec ch. 5, geometry/granular/README.md): grains, media, VPT with the diffusion switch.
target_sources(appfab PRIVATE cmd_granular.cpp)
target_link_libraries(appfab PRIVATE appfab::granular appfab::cam)

# compare, database add|build|design (spec §3.9.2, §3.5.1): the lab's loop.
target_sources(appfab PRIVATE cmd_compare.cpp cmd_database.cpp)
target_link_libraries(appfab PRIVATE appfab::recipe appfab::fit appfab::editor)

# Build time: every noun file includes CLI11 (header-only, ~8 s of code generation per file at -O3),
# so the noun files are compiled in unity batches; each keeps its helpers in an anonymous namespace
# with names that do not clash.
set_target_properties(appfab PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
