quadtune_add_test(observer_response_test SOURCES observer_response_test.cc LIBS quadtune::cost)
