# Stream tools (issue 3): recording storage units, and integration tests that start the real
# launcher, recorder, replay and tap processes.
fires_doctest(test_recording SOURCES test_recording.cpp LIBS fires_graph SQLite::SQLite3 TIMEOUT 60)
