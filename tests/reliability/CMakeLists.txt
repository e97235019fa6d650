# Fault tests of issue 10: real mocap-server / mocap-client processes over loopback TCP
# (tests/reliability/process_harness.h). Each takes 5-10 s; label `fault`.
foreach(unit client_kill slow_clients server_restart)
  mocap_add_test(reliability ${unit} SOURCES ${unit}_test.cc LIBS mocap_server LABELS fault)
  add_dependencies(test_reliability_${unit} mocap-server mocap-client)
endforeach()
# Too slow under ThreadSanitizer (scripts/test-sanitizers tsan leaves label slow_under_tsan out):
# there the processes deliver frames up to 1 s late (p99 1009 ms, 139-369 frames late of 600,
# measured 2026-12-16 on the 2-core CI machine), so the frames-late / latency / views
# assertions fail with no TSan report; server_restart failed the same way in 1 of 3 runs
# (37 frames late). They all still run under ASan and in scripts/test.
# RUN_SERIAL: they time real processes (a restarted client back in the solution within 1 s:
# about 300 ms on the idle machine, 250 ms of it the client's start-up linking OpenCV's 260
# shared libraries; 1077 ms once beside the other tests and a build, 2026-12-16).
# Network trouble without netem (a delaying proxy in the test), in-process: 4 s, label `fault`.
mocap_add_test(reliability network_trouble SOURCES network_trouble_test.cc
  LIBS mocap_server mocap_client LABELS fault)
set_tests_properties(reliability/network_trouble PROPERTIES RUN_SERIAL TRUE)
set_tests_properties(reliability/client_kill reliability/slow_clients reliability/server_restart
  PROPERTIES
  LABELS "fault;slow_under_tsan"
  RUN_SERIAL TRUE)
