// Stub of SimpleFOC 2.3.4 src/common/defaults.h (the default gains and limits the FOCMotor
// members start with). Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_DEFAULTS_H
#define MILABOT_STUB_SIMPLEFOC_DEFAULTS_H

#define DEF_POWER_SUPPLY 12.0f
#define DEF_PID_VEL_P 0.5f
#define DEF_PID_VEL_I 10.0f
#define DEF_PID_VEL_D 0.0f
#define DEF_PID_VEL_RAMP 1000.0f
#define DEF_PID_VEL_LIMIT (DEF_POWER_SUPPLY)
#define DEF_PID_CURR_P 3
#define DEF_PID_CURR_I 300.0f
#define DEF_PID_CURR_D 0.0f
#define DEF_PID_CURR_RAMP 0
#define DEF_PID_CURR_LIMIT (DEF_POWER_SUPPLY)
#define DEF_CURR_FILTER_Tf 0.005f
#define DEF_CURRENT_LIM 2.0f
#define DEF_MON_DOWNSMAPLE 100
#define DEF_MOTION_DOWNSMAPLE 0
#define DEF_P_ANGLE_P 20.0f
#define DEF_VEL_LIM 20.0f
#define DEF_INDEX_SEARCH_TARGET_VELOCITY 1.0f
#define DEF_VOLTAGE_SENSOR_ALIGN 3.0f
#define DEF_VEL_FILTER_Tf 0.005f
#define DEF_PWM_FREQUENCY 25000

#endif  // MILABOT_STUB_SIMPLEFOC_DEFAULTS_H
