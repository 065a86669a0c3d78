# Vision front end: accuracy of the synthetic rig + blob detector chain, and integration tests
# that launch the real nodes.
fires_doctest(test_blob_accuracy SOURCES test_blob_accuracy.cpp LIBS fires_camera_sim fires_blob_detector TIMEOUT 120 LABELS vision)
