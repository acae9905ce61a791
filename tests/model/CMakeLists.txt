quadtune_add_test(model_plant_test SOURCES plant_test.cc LIBS quadtune::model)
quadtune_add_test(model_mixer_test SOURCES mixer_test.cc LIBS quadtune::model)
quadtune_add_test(model_airframe_test SOURCES airframe_test.cc LIBS quadtune::model)
quadtune_add_test(model_rotors_test SOURCES rotors_test.cc LIBS quadtune::model)
