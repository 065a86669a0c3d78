fires_doctest(test_msgs_codec SOURCES test_codec.cpp LIBS fires_msgs)
fires_doctest(test_msgs_wire_fuzz SOURCES test_wire_fuzz.cpp LIBS fires_runtime)
