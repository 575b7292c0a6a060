# firefleet_dds: the only library that includes Fast DDS. Participant from an XML profile, typed
# RAII readers and writers, topic names and QoS, conversions and validation of messages.
add_library(firefleet_dds
  cdr_codec.cc
  convert.cc
  fault_transport.cc
  participant.cc
  security.cc
  stop_signal.cc
  topics.cc
)
target_link_libraries(firefleet_dds
  PUBLIC firefleet_core firefleet_robots firefleet_idl
  PRIVATE fastrtps fastcdr Threads::Threads)

# Command-line helpers shared by the node mains and `firefleet launch`.
add_library(firefleet_dds_options
  dds_options.cc
)
target_link_libraries(firefleet_dds_options
  PUBLIC firefleet_dds Boost::program_options)
