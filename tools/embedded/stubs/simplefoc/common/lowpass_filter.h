// Stub of SimpleFOC 2.3.4 src/common/lowpass_filter.h. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_LOWPASS_FILTER_H
#define MILABOT_STUB_SIMPLEFOC_LOWPASS_FILTER_H

class LowPassFilter {
 public:
  LowPassFilter(float Tf);
  ~LowPassFilter() = default;

  float operator()(float x);
  float Tf;  //!< Low pass filter time constant

 protected:
  unsigned long timestamp_prev;
  float y_prev;
};

#endif  // MILABOT_STUB_SIMPLEFOC_LOWPASS_FILTER_H
