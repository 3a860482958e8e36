# LAN deployment through a Fast DDS Discovery Server between network namespaces that the test
# creates and removes (root only; otherwise it reports itself skipped, exit 77).
add_test(NAME lan_namespaces
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lan_namespaces.sh $<TARGET_FILE:trajswarm>
    ${CMAKE_SOURCE_DIR}/deploy)
set_tests_properties(lan_namespaces PROPERTIES
  TIMEOUT 180
  LABELS "dds;lan"
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK netns)

# The same with DDS Security on the named-peers LAN profiles (no Discovery Server: Fast DDS 2.9.1
# cannot carry secure discovery through one); also checks that no frame between the namespaces
# carries the scenario in clear, and that a participant without a certificate is not answered.
add_test(NAME lan_namespaces_secure
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lan_namespaces.sh $<TARGET_FILE:trajswarm>
    ${CMAKE_SOURCE_DIR}/deploy --secure)
set_tests_properties(lan_namespaces_secure PROPERTIES
  TIMEOUT 180
  LABELS "dds;lan;security"
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK netns)

# Every test above runs inside the suite-wide loopback guard (cmake/LoopbackGuard.cmake).
trajswarm_guard_dds_tests()
