# Editor suites run in a real window under xvfb-run (see mg_add_test GUI).
