# Docs that must match the code (issue 17): the top-level README's LCM channel table against the
# channel constants (onboard/msgs) and what each process publishes and reads (its sources).
# --self-test also proves the check catches a removed / added row, a wrong type and a wrong process.
polibot_add_script_test(test_docs_channel_table
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_channel_table.py
          --source-dir ${CMAKE_SOURCE_DIR} --self-test
  TIMEOUT 30 LABELS docs)
