"""Talking to robots: the host side of the host protocol (docs/host-protocol.md).

- `protocol`: envelope encoding, the HMAC-SHA256 challenge-response, key files.
- `client`: `RobotLink` (one authenticated WebSocket connection) and `JobRunner` (pushes a step
  program in chunks within the robot's window, follows events and telemetry, resumes after a
  dropped connection without repeating or skipping a step).
- `provision`: storing Wi-Fi credentials, key and calibration over USB serial.
"""
