# SPDX-License-Identifier: MIT
# att_drivers: the sensor interfaces (sensor.hpp, mag.hpp), the bus layer (Linux
# i2c-dev), one folder per chip (mpu6050/: register map, raw counts to units, driver;
# hmc5883l/, qmc5883l/ on mag_chip.hpp) and the register-level simulators (sim/).
# Users include "drivers/sensor.hpp", "drivers/mpu6050/...", "drivers/sim/...".
add_library(att_drivers STATIC
  bus.cpp
  clock.cpp
  gpiod_edges.cpp
  linux_i2c_bus.cpp
  registry.cpp
  recovery.cpp
  sample_clock.cpp
  mpu6050/units.cpp
  mpu6050/mpu6050.cpp
  mpu6050/self_test.cpp
  mpu6050/entry.cpp
  mag_chip.cpp
  mag_registry.cpp
  hmc5883l/hmc5883l.cpp
  hmc5883l/entry.cpp
  qmc5883l/qmc5883l.cpp
  qmc5883l/entry.cpp
  sim/dlpf.cpp
  sim/scenario.cpp
  sim/i2c_adapter.cpp
  sim/mag_sim.cpp
  sim/mag_field.cpp
  sim/mag_entry.cpp
  sim/mpu6050_sim.cpp
  sim/entry.cpp
  iio/sysfs.cpp
  iio/iio_imu.cpp
  iio/entry.cpp)
target_include_directories(att_drivers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# libi2c (Debian libi2c-dev): <i2c/smbus.h>, i2c_smbus_* helpers.
find_library(ATT_I2C_LIBRARY NAMES i2c REQUIRED)
find_path(ATT_I2C_INCLUDE_DIR NAMES i2c/smbus.h REQUIRED)
target_include_directories(att_drivers SYSTEM PRIVATE ${ATT_I2C_INCLUDE_DIR})
# libgpiod v1 (Debian libgpiod-dev): the data-ready line (data_ready.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
target_link_libraries(att_drivers PUBLIC att_core att_files ${ATT_I2C_LIBRARY}
                      PRIVATE PkgConfig::GPIOD att_warnings)
set_target_properties(att_drivers PROPERTIES POSITION_INDEPENDENT_CODE ON)
