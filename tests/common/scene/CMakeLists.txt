fluidcast_test(test_scene SOURCES test_scene.cpp LIBS fluidcast::scene)
