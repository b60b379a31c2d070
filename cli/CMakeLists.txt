# The job runner: all JSON and file handling lives here, in stickslip_jobs;
# the executable is only the command-line front end. Dependencies point one
# way: stickslip::sim <- stickslip::jobs <- stickslip.
add_library(stickslip_jobs
  csv.cc
  distributed_search.cc
  ensemble_job.cc
  executor.cc
  identify_job.cc
  job.cc
  job_common.cc
  journal.cc
  json_identify.cc
  json_libsim.cc
  fields.cc
  schema.cc
  json_reader.cc
  json_sweep.cc
  json_uq.cc
  message.cc
  mpi_transport.cc
  optimize_job.cc
  output_dir.cc
  plot.cc
  simulate_job.cc
  suggest.cc
  sweep_job.cc
  synthesize_job.cc
  trace_csv.cc
)
add_library(stickslip::jobs ALIAS stickslip_jobs)
target_include_directories(stickslip_jobs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_compile_features(stickslip_jobs PUBLIC cxx_std_17)
target_compile_options(stickslip_jobs PRIVATE -Wall -Wextra)
target_link_libraries(stickslip_jobs PUBLIC stickslip::sim nlohmann_json::nlohmann_json)
target_link_libraries(stickslip_jobs PUBLIC stickslip::optimize)
target_link_libraries(stickslip_jobs PUBLIC stickslip::identify)
target_link_libraries(stickslip_jobs PUBLIC stickslip::uq)
# MPI stays inside mpi_transport.cc: the only file compiled with it.
if(STICKSLIP_HAVE_MPI)
  target_link_libraries(stickslip_jobs PRIVATE MPI::MPI_CXX)
  set_source_files_properties(mpi_transport.cc PROPERTIES
    COMPILE_DEFINITIONS STICKSLIP_HAVE_MPI)
endif()

add_executable(stickslip main.cc)
target_compile_options(stickslip PRIVATE -Wall -Wextra)
target_compile_definitions(stickslip PRIVATE STICKSLIP_VERSION="${PROJECT_VERSION}")
target_link_libraries(stickslip PRIVATE stickslip::jobs CLI11::CLI11)
install(TARGETS stickslip RUNTIME DESTINATION bin)
