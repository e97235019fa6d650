# Fault tests of issue 10: real mocap-server / mocap-client processes over loopback TCP
# (tests/reliability/process_harness.h). Each takes 5-10 s; label `fault`.
foreach(unit client_kill slow_clients server_restart)
  mocap_add_test(reliability ${unit} SOURCES ${unit}_test.cc LIBS mocap_server LABELS fault)
  add_dependencies(test_reliability_${unit} mocap-server mocap-client)
endforeach()
