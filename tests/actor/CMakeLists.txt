flotilla_test(actor_test SOURCES exploration_test.cc LIBS flotilla_actor)
