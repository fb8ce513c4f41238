# Issue 17 item 3: function length / cyclomatic complexity limits (lizard), also `make lint`.
find_program(POLIBOT_LIZARD lizard)
if(NOT POLIBOT_LIZARD)
  # Not fatal for the build: the test fails with the same message, so `make test` cannot pass
  # silently without the lint.
  message(WARNING "lizard not found: test_lint will fail. Install it with 'make deps' "
                  "(tools/install_deps.sh).")
endif()
polibot_add_script_test(test_lint
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_lint.sh ${POLIBOT_LIZARD} TIMEOUT 120)
