"""Fast LIBERO simulation: scene built once, fused OSC stepping, soft resets, Gymnasium env."""
