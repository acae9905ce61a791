quadtune_add_test(cluster_test SOURCES cluster_test.cc LIBS quadtune::cluster)
