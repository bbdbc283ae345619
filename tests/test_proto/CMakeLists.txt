# Shared protocol contracts, robot side: the step/Envelope vectors through nanopb, decoder
# robustness (randomised, under the sanitizers), and the USB-serial framing.
milabot_add_gtest(test_proto
  SOURCES json_reader.cpp pb_reflect.cpp vectors.cpp test_vectors.cpp test_mutation.cpp
          test_serial_frame.cpp
  LIBS milabot_proto milabot_protocol)
