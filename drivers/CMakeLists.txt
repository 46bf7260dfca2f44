# att_drivers: the bus layer (Linux i2c-dev), the MPU-6050 driver and its
# register-level simulator. Users include "drivers/mpu6050.hpp", "drivers/sim/...".
add_library(att_drivers STATIC
  bus.cpp
  clock.cpp
  linux_i2c_bus.cpp
  mpu6050.cpp
  sim/scenario.cpp
  sim/mpu6050_sim.cpp)
target_include_directories(att_drivers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# libi2c (Debian libi2c-dev): <i2c/smbus.h>, i2c_smbus_* helpers.
find_library(ATT_I2C_LIBRARY NAMES i2c REQUIRED)
find_path(ATT_I2C_INCLUDE_DIR NAMES i2c/smbus.h REQUIRED)
target_include_directories(att_drivers SYSTEM PRIVATE ${ATT_I2C_INCLUDE_DIR})
target_link_libraries(att_drivers PUBLIC att_core ${ATT_I2C_LIBRARY} PRIVATE att_warnings)
set_target_properties(att_drivers PROPERTIES POSITION_INDEPENDENT_CODE ON)
