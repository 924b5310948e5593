//! The live servo: `Servo::tick` on a 1 kHz thread fed by a real device.
