# README.md and docs/ against the repository and the built executables' --help.
flotilla_test(docs_check_test SOURCES docs_check_test.cc)
add_dependencies(docs_check_test flotilla flotilla-learner flotilla-actor)
