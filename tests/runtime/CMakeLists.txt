#The onboard runtime's adapters (docs/onboard.md): links, and the MAVLink PX4 offboard adapter
#against a model of PX4's offboard behaviour (fake_px4.h) over an in-memory link and a manual
#clock, so the hand - shake and the failsafes run in simulated time.
vantage_test(runtime_mavlink_test SOURCES link_test.cc mavlink_vehicle_test.cc LIBS
                 vantage_runtime_mavlink vantage_formats_mavlink)
