//! End-to-end tests: the monitor server and the robot client over real TCP on loopback.

mod server_protocol;
