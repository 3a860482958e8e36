# trajswarm_add_case_tests(PREFIX SCRIPT PROGRAM TIMEOUT DOMAINS FIRST LAST [FIRST LAST...]
#                          CASES CASE...)
# One ctest test PREFIX_CASE per case: `bash SCRIPT CASE DOMAIN trajswarm PROGRAM deploy`, each on
# the next DDS domain of the ranges given (FIRST to LAST, then the next range), labelled dds.
# Used by the multi-process tests whose script runs one named case (tests/hostile,
# tests/security); a case beyond the ranges is a configure error, never a shared domain.
function(trajswarm_add_case_tests prefix script program timeout)
  cmake_parse_arguments(PARSE_ARGV 4 ARG "" "" "DOMAINS;CASES")
  set(domains)
  while(ARG_DOMAINS)
    list(POP_FRONT ARG_DOMAINS first last)
    foreach(domain RANGE ${first} ${last})
      list(APPEND domains ${domain})
    endforeach()
  endwhile()
  foreach(case ${ARG_CASES})
    if(NOT domains)
      message(FATAL_ERROR "${prefix}: more cases than DDS domains")
    endif()
    list(POP_FRONT domains domain)
    add_test(NAME ${prefix}_${case}
      COMMAND bash ${script} ${case} ${domain} $<TARGET_FILE:trajswarm> $<TARGET_FILE:${program}>
        ${TRAJSWARM_DEPLOY_DIR})
    set_tests_properties(${prefix}_${case} PROPERTIES TIMEOUT ${timeout} LABELS dds)
  endforeach()
endfunction()
