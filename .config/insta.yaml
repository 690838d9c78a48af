behavior:
  # CI never writes snapshots; a mismatch fails the test.
  update: no
