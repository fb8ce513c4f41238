# tools/suspension_model/geometry_family_summary.py: the family study's summary classifies and
# summarises synthetic validate results (four wheels down / W3 hanging, S3 top-out, static filter).
polibot_add_script_test(test_tools_geometry_family_summary
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_geometry_family_summary.sh TIMEOUT 60)
