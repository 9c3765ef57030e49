"""The embedded default: a MuJoCo tabletop with a Franka Panda and scripted demos."""
