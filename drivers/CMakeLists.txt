# Filled in by the driver issue (bus layer, MPU-6050 driver, simulator).
