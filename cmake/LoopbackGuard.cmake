# Filled in by the loopback-guard work.
function(trajswarm_guard_dds_tests)
endfunction()
