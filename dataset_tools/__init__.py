"""LeRobot v3 reading/writing helpers, the RAIN label schema and meta/rain/."""
