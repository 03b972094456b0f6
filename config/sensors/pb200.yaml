# GPS, gyrocompass and anemometer noise models (thesis section 2.2.4), sized from the Airmar
# PB200 WeatherStation figures the thesis quotes: GPS within 3 m, heading within
# 2 deg.  Loaded by dp_core.sensors.load_sensors.  The spec figures are used as
# the standard deviation of white Gaussian noise (per axis for the GPS), as the
# thesis does.  Set `noise: false` for the noise-free thesis experiments 1-5.
sensors:
  gps:
    sigma_horizontal:
      value: 3.0
      unit: m
      source: "thesis 2.2.4: Airmar PB200 GPS accuracy 3 m, used as 1-sigma per axis (north, east)"
    rate:
      value: 1.0
      unit: Hz
      source: "estimate: 1 Hz position fix, the usual default output rate of a marine GPS (NMEA)"
    datum:
      lat0: {value: 58.0, unit: deg, source: "choice: open sea in the central North Sea, WGS-84"}
      lon0: {value: 2.0, unit: deg, source: "choice: open sea in the central North Sea, WGS-84"}
      h0:
        value: 0.0
        unit: m
        source: "choice: local frame origin on the WGS-84 ellipsoid (geoid separation and antenna height ignored)"
    dropout_probability: 0.0   # probability a fix is lost (fault tests)
    bias_north: {value: 0.0, unit: m, source: "no bias by default (fault tests set one)"}
    bias_east: {value: 0.0, unit: m, source: "no bias by default (fault tests set one)"}
    noise: true
  gyro:
    sigma:
      value: 2.0
      unit: deg
      source: "thesis 2.2.4: Airmar PB200 heading accuracy 2 deg, used as 1-sigma"
    rate:
      value: 10.0
      unit: Hz
      source: "estimate: 10 Hz heading output, typical of a marine heading sensor and the controller rate"
    rate_of_turn_sigma:
      value: 0.1
      unit: deg/s
      source: >-
        estimate: the PB200 sends a rate of turn (NMEA ROT, 2 Hz by default, configurable
        like the heading) from its solid-state rate gyro; Airmar states no accuracy for
        it, 0.1 deg/s (6 deg/min) 1-sigma white noise is a conservative figure for a
        MEMS rate gyro; sent with every heading sample (sensor_msgs/Imu angular_velocity)
    bias: {value: 0.0, unit: deg, source: "no bias by default (fault tests set one)"}
    dropout_probability: 0.0   # probability a heading sample is lost (fault tests)
    noise: true
  # Apparent (relative) wind for the controller's wind feed-forward: the PB200 is a
  # weather station with an ultrasonic anemometer (dp_core.sensors.Anemometer).
  anemometer:
    sigma_speed_fraction:
      value: 0.05
      unit: "1"
      source: >-
        estimate: 5 % of the reading, the accuracy usually quoted for ultrasonic marine
        anemometers above a few m/s, used as 1-sigma white noise; mast flow distortion
        is not modelled
    sigma_direction:
      value: 3.0
      unit: deg
      source: "estimate: 3 deg, the direction accuracy usually quoted for ultrasonic marine anemometers, as 1-sigma"
    rate:
      value: 2.0
      unit: Hz
      source: "estimate: 2 Hz apparent-wind output (NMEA MWV), of the order of marine weather stations"
    dropout_probability: 0.0   # probability a sample is lost (fault tests)
    noise: true
