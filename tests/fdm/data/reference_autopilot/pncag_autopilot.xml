<?xml version="1.0"?>
<!--
  THE REFERENCE for tests/fdm/test_fdm_autopilot.py: the autopilot as one component per signal, the layout
  aircraft/pncag_autopilot.xml replaced; the shipped file must fly its floats. Not loaded by the package.

  pncag_fdm inner-loop autopilot, run by JSBSim inside its own step (C++).

  Loaded by pncag_fdm.fdm.aircraft.JSBSimAircraft as <system file="pncag_autopilot"/>
  of a wrapper of the wheel's aircraft model. JSBSim loads every <system> before the
  <flight_control>, so these commands reach the airframe's FCS in the same frame.

  Input: an acceleration command vector (local-geodetic ENU, m/s^2) held between guidance
  updates. It is decomposed every frame along the inertial velocity u (along-track),
  horizontally normal to it (n_h, positive left) and vertically normal to it (n_v, up);
  same definitions as pncag_fdm.guidance.types.normal_accel_enu.

    horizontal -> bank command phi = -atan((a_h + k_ahi int(a_h - a_h,achieved)) / g) (coordinated turn; positive bank
                  turns right, a_h is positive left), bank-limited
               -> roll-rate command p = k_phi (phi_cmd - phi), roll-rate limited
               -> aileron = trim + ff p_cmd + PI(p_cmd - p)
    vertical   -> reference model gamma_ref' = a_v / V, h_ref' = V sin(gamma_ref);
                  a_des = a_v + k_h e_h + k_gamma V e_gamma + k_hi int(e_h)
                  n_cmd = (cos gamma + a_des / g) / cos phi, clipped to the load-factor band
                  q_cmd = (g / V) (n_cmd - cos gamma cos phi)
               -> elevator increment on the trim = -(ff q_cmd + PI(q_cmd - q)) (nose up < 0)
    sideslip   -> rudder = trim + PI(beta)
    along      -> speed reference = base + int(a_along) (autothrottle) or base (drop)
               -> throttle = trim + PI(v_ref - v_true), clipped to the profile's range

  Every integrator holds (PID trigger = 1) while its output saturates (anti-windup).
  Gains and limits are properties set from the airframe profile by Python before the
  autopilot is engaged (pncag/engaged = 1, after trim). All pncag/* quantities are SI.
  The envelope flag sums 1 stall, 2 overspeed, 4 ground, and is NaN when the state is
  non-finite (0 * NaN), so Python reads one number per step.
-->
<system name="pncag autopilot">

  <!-- interface, written by Python -->
  <property value="0">pncag/engaged</property>
  <property value="0">pncag/cmd/a-east-mps2</property>
  <property value="0">pncag/cmd/a-north-mps2</property>
  <property value="0">pncag/cmd/a-up-mps2</property>
  <property value="0">pncag/cmd/along-enable</property>
  <property value="100">pncag/ref/speed-base-mps</property>
  <property value="0">pncag/ref/gamma0-rad</property>
  <property value="0">pncag/ref/h0-m</property>
  <property value="0">pncag/trim/aileron</property>
  <property value="0">pncag/trim/rudder</property>
  <property value="0">pncag/trim/throttle</property>
  <property value="0">pncag/dist/elevator</property>
  <property value="0">pncag/gain/k-phi</property>
  <property value="0">pncag/gain/ah-ki</property>
  <property value="0">pncag/gain/roll-ff</property>
  <property value="0">pncag/gain/roll-kp</property>
  <property value="0">pncag/gain/roll-ki</property>
  <property value="0">pncag/gain/k-h</property>
  <property value="0">pncag/gain/k-gamma</property>
  <property value="0">pncag/gain/k-hi</property>
  <property value="0">pncag/gain/q-ff</property>
  <property value="0">pncag/gain/q-kp</property>
  <property value="0">pncag/gain/q-ki</property>
  <property value="0">pncag/gain/beta-kp</property>
  <property value="0">pncag/gain/beta-ki</property>
  <property value="0">pncag/gain/v-kp</property>
  <property value="0">pncag/gain/v-ki</property>
  <property value="0.5">pncag/lim/bank-rad</property>
  <property value="0.5">pncag/lim/roll-rate-rad_sec</property>
  <property value="0">pncag/lim/n-min</property>
  <property value="2">pncag/lim/n-max</property>
  <!-- flight-path reference bound (design limit, rad): the reference model never asks for a steeper path -->
  <property value="0.35">pncag/lim/gamma-ref-rad</property>
  <property value="0.5">pncag/lim/elevator-inc</property>
  <property value="1">pncag/lim/aileron</property>
  <property value="0.3">pncag/lim/rudder-inc</property>
  <property value="0">pncag/lim/throttle-min</property>
  <property value="1">pncag/lim/throttle-max</property>
  <property value="50">pncag/lim/speed-ref-min-mps</property>
  <property value="300">pncag/lim/speed-ref-max-mps</property>
  <property value="0.5">pncag/lim/alpha-max-rad</property>
  <property value="400">pncag/lim/overspeed-mps</property>
  <property value="0">pncag/lim/ground-m</property>

  <channel name="pncag sensors">
    <!-- always executed: the envelope flag and the velocity frame also during trim -->
    <pure_gain name="pncag/v/vn-mps"><input>velocities/v-north-fps</input><gain>0.3048</gain></pure_gain>
    <pure_gain name="pncag/v/ve-mps"><input>velocities/v-east-fps</input><gain>0.3048</gain></pure_gain>
    <pure_gain name="pncag/v/vd-mps"><input>velocities/v-down-fps</input><gain>0.3048</gain></pure_gain>
    <pure_gain name="pncag/v/tas-mps"><input>velocities/vtrue-fps</input><gain>0.3048</gain></pure_gain>
    <pure_gain name="pncag/v/h-m"><input>position/h-sl-ft</input><gain>0.3048</gain></pure_gain>
    <fcs_function name="pncag/v/vh-mps">
      <function><max><value>1.0</value><pow><sum>
        <product><property>pncag/v/vn-mps</property><property>pncag/v/vn-mps</property></product>
        <product><property>pncag/v/ve-mps</property><property>pncag/v/ve-mps</property></product>
      </sum><value>0.5</value></pow></max></function>
    </fcs_function>
    <fcs_function name="pncag/v/v-mps">
      <function><max><value>1.0</value><pow><sum>
        <product><property>pncag/v/vh-mps</property><property>pncag/v/vh-mps</property></product>
        <product><property>pncag/v/vd-mps</property><property>pncag/v/vd-mps</property></product>
      </sum><value>0.5</value></pow></max></function>
    </fcs_function>
    <fcs_function name="pncag/envelope-flag">
      <function><sum>
        <gt><property>aero/alpha-rad</property><property>pncag/lim/alpha-max-rad</property></gt>
        <product><value>2</value><gt><property>pncag/v/tas-mps</property><property>pncag/lim/overspeed-mps</property></gt></product>
        <product><value>4</value><lt><product><value>0.3048</value><property>position/h-agl-ft</property></product><property>pncag/lim/ground-m</property></lt></product>
        <product><value>0</value><sum>
          <property>aero/alpha-rad</property><property>pncag/v/tas-mps</property><property>position/h-agl-ft</property>
          <property>pncag/v/vn-mps</property><property>pncag/v/ve-mps</property><property>pncag/v/vd-mps</property>
          <property>attitude/phi-rad</property><property>attitude/theta-rad</property>
          <property>velocities/p-aero-rad_sec</property><property>velocities/q-aero-rad_sec</property>
        </sum></product>
      </sum></function>
    </fcs_function>
    <!-- achieved inertial acceleration (local-geodetic ENU), derivative filtered at 0.05 s: telemetry only -->
    <lead_lag_filter name="pncag/acc/east-mps2"><input>pncag/v/ve-mps</input><c1>1</c1><c2>0</c2><c3>0.05</c3><c4>1</c4></lead_lag_filter>
    <lead_lag_filter name="pncag/acc/north-mps2"><input>pncag/v/vn-mps</input><c1>1</c1><c2>0</c2><c3>0.05</c3><c4>1</c4></lead_lag_filter>
    <lead_lag_filter name="pncag/acc/down-mps2"><input>pncag/v/vd-mps</input><c1>1</c1><c2>0</c2><c3>0.05</c3><c4>1</c4></lead_lag_filter>
  </channel>

  <channel name="pncag command decomposition" execute="pncag/engaged">
    <!-- a_h = (-vn aE + ve aN) / vh (left of the velocity) -->
    <fcs_function name="pncag/a/h-mps2">
      <function><quotient><sum>
        <product><value>-1</value><property>pncag/v/vn-mps</property><property>pncag/cmd/a-east-mps2</property></product>
        <product><property>pncag/v/ve-mps</property><property>pncag/cmd/a-north-mps2</property></product>
      </sum><property>pncag/v/vh-mps</property></quotient></function>
    </fcs_function>
    <!-- a_v = aU vh / V = aU cos(gamma): the vertical-normal acceleration that gives the commanded
         vertical component once the horizontal along-track part is dropped. A horizontal command
         thus asks for no vertical acceleration at any flight-path angle (the orthogonal
         decomposition would leak -sin(gamma) times its along-track part into the vertical loop) -->
    <fcs_function name="pncag/a/v-mps2">
      <function><quotient><product><property>pncag/cmd/a-up-mps2</property><property>pncag/v/vh-mps</property></product>
        <property>pncag/v/v-mps</property></quotient></function>
    </fcs_function>
    <!-- a_along = (ve aE + vn aN - vd aU) / V, only in autothrottle mode -->
    <fcs_function name="pncag/a/along-mps2">
      <function><product><property>pncag/cmd/along-enable</property><quotient><sum>
        <product><property>pncag/v/ve-mps</property><property>pncag/cmd/a-east-mps2</property></product>
        <product><property>pncag/v/vn-mps</property><property>pncag/cmd/a-north-mps2</property></product>
        <product><value>-1</value><property>pncag/v/vd-mps</property><property>pncag/cmd/a-up-mps2</property></product>
      </sum><property>pncag/v/v-mps</property></quotient></product></function>
    </fcs_function>
  </channel>

  <channel name="pncag roll" execute="pncag/engaged">
    <!-- achieved horizontal normal acceleration; its error is integrated onto the command -->
    <fcs_function name="pncag/roll/ah-meas-mps2">
      <function><quotient><sum>
        <product><value>-1</value><property>pncag/v/vn-mps</property><property>pncag/acc/east-mps2</property></product>
        <product><property>pncag/v/ve-mps</property><property>pncag/acc/north-mps2</property></product>
      </sum><property>pncag/v/vh-mps</property></quotient></function>
    </fcs_function>
    <summer name="pncag/roll/ah-err-mps2">
      <input>pncag/a/h-mps2</input><input>-pncag/roll/ah-meas-mps2</input>
    </summer>
    <pid name="pncag/roll/ah-int-mps2">
      <input>pncag/roll/ah-err-mps2</input><kp>0</kp><ki>pncag/gain/ah-ki</ki><kd>0</kd>
      <trigger>pncag/sat/bank</trigger>
    </pid>
    <fcs_function name="pncag/roll/bank-cmd-raw-rad">
      <function><product><value>-1</value><atan><quotient>
        <sum><property>pncag/a/h-mps2</property><property>pncag/roll/ah-int-mps2</property></sum><value>9.80665</value>
      </quotient></atan></product></function>
    </fcs_function>
    <pure_gain name="pncag/roll/bank-cmd-rad">
      <input>pncag/roll/bank-cmd-raw-rad</input><gain>1</gain>
      <clipto><min>-pncag/lim/bank-rad</min><max>pncag/lim/bank-rad</max></clipto>
    </pure_gain>
    <fcs_function name="pncag/sat/bank">
      <function><gt><abs><property>pncag/roll/bank-cmd-raw-rad</property></abs><property>pncag/lim/bank-rad</property></gt></function>
    </fcs_function>
    <fcs_function name="pncag/roll/p-cmd-raw-rad_sec">
      <function><product><property>pncag/gain/k-phi</property><difference>
        <property>pncag/roll/bank-cmd-rad</property><property>attitude/phi-rad</property>
      </difference></product></function>
    </fcs_function>
    <pure_gain name="pncag/roll/p-cmd-rad_sec">
      <input>pncag/roll/p-cmd-raw-rad_sec</input><gain>1</gain>
      <clipto><min>-pncag/lim/roll-rate-rad_sec</min><max>pncag/lim/roll-rate-rad_sec</max></clipto>
    </pure_gain>
    <fcs_function name="pncag/sat/roll-rate">
      <function><gt><abs><property>pncag/roll/p-cmd-raw-rad_sec</property></abs><property>pncag/lim/roll-rate-rad_sec</property></gt></function>
    </fcs_function>
    <summer name="pncag/roll/p-err-rad_sec">
      <input>pncag/roll/p-cmd-rad_sec</input><input>-velocities/p-aero-rad_sec</input>
    </summer>
    <pid name="pncag/roll/pi">
      <input>pncag/roll/p-err-rad_sec</input>
      <kp>pncag/gain/roll-kp</kp><ki>pncag/gain/roll-ki</ki><kd>0</kd>
      <trigger>pncag/aw/aileron</trigger>
    </pid>
    <fcs_function name="pncag/roll/aileron-raw">
      <function><sum>
        <property>pncag/trim/aileron</property>
        <product><property>pncag/gain/roll-ff</property><property>pncag/roll/p-cmd-rad_sec</property></product>
        <property>pncag/roll/pi</property>
      </sum></function>
    </fcs_function>
    <pure_gain name="pncag/roll/aileron">
      <input>pncag/roll/aileron-raw</input><gain>1</gain>
      <clipto><min>-pncag/lim/aileron</min><max>pncag/lim/aileron</max></clipto>
      <output>fcs/aileron-cmd-norm</output>
    </pure_gain>
    <fcs_function name="pncag/sat/aileron">
      <function><gt><abs><property>pncag/roll/aileron-raw</property></abs><property>pncag/lim/aileron</property></gt></function>
    </fcs_function>
    <!-- conditional integration: hold only while integrating would push further into the limit -->
    <fcs_function name="pncag/aw/aileron">
      <function><and><property>pncag/sat/aileron</property><gt><product>
        <property>pncag/roll/aileron-raw</property><property>pncag/gain/roll-ki</property><property>pncag/roll/p-err-rad_sec</property>
      </product><value>0</value></gt></and></function>
    </fcs_function>
  </channel>

  <channel name="pncag pitch" execute="pncag/engaged">
    <!-- reference model: gamma_ref = gamma0 + int(a_v / V), h_ref = h0 + int(V sin gamma_ref) -->
    <!-- the reference turns no faster than the load-factor band allows ((n - 1) g / V), and its
         integrator holds at the flight-path bound (anti-windup of the reference model): an impulsive
         or unbounded command cannot wind the reference away from what the airframe can follow -->
    <fcs_function name="pncag/pitch/gamma-rate-min">
      <function><quotient><product><difference><property>pncag/lim/n-min</property><value>1</value></difference>
        <value>9.80665</value></product><property>pncag/v/v-mps</property></quotient></function>
    </fcs_function>
    <fcs_function name="pncag/pitch/gamma-rate-max">
      <function><quotient><product><difference><property>pncag/lim/n-max</property><value>1</value></difference>
        <value>9.80665</value></product><property>pncag/v/v-mps</property></quotient></function>
    </fcs_function>
    <fcs_function name="pncag/pitch/gamma-rate-cmd">
      <function><quotient><property>pncag/a/v-mps2</property><property>pncag/v/v-mps</property></quotient></function>
      <clipto><min>pncag/pitch/gamma-rate-min</min><max>pncag/pitch/gamma-rate-max</max></clipto>
    </fcs_function>
    <fcs_function name="pncag/aw/gamma-ref">
      <function><or>
        <and><gt><property>pncag/pitch/gamma-ref-rad</property><property>pncag/lim/gamma-ref-rad</property></gt>
             <gt><property>pncag/pitch/gamma-rate-cmd</property><value>0</value></gt></and>
        <and><lt><property>pncag/pitch/gamma-ref-rad</property><product><value>-1</value><property>pncag/lim/gamma-ref-rad</property></product></lt>
             <lt><property>pncag/pitch/gamma-rate-cmd</property><value>0</value></lt></and>
      </or></function>
    </fcs_function>
    <pid name="pncag/pitch/gamma-int">
      <input>pncag/pitch/gamma-rate-cmd</input><kp>0</kp><ki>1</ki><kd>0</kd>
      <trigger>pncag/aw/gamma-ref</trigger>
    </pid>
    <summer name="pncag/pitch/gamma-ref-rad">
      <input>pncag/ref/gamma0-rad</input><input>pncag/pitch/gamma-int</input>
    </summer>
    <fcs_function name="pncag/pitch/h-rate-ref">
      <function><product><property>pncag/v/v-mps</property><sin><property>pncag/pitch/gamma-ref-rad</property></sin></product></function>
    </fcs_function>
    <pid name="pncag/pitch/h-int">
      <input>pncag/pitch/h-rate-ref</input><kp>0</kp><ki>1</ki><kd>0</kd>
    </pid>
    <summer name="pncag/pitch/h-ref-m">
      <input>pncag/ref/h0-m</input><input>pncag/pitch/h-int</input>
    </summer>
    <summer name="pncag/pitch/h-err-m">
      <input>pncag/pitch/h-ref-m</input><input>-pncag/v/h-m</input>
    </summer>
    <summer name="pncag/pitch/gamma-err-rad">
      <input>pncag/pitch/gamma-ref-rad</input><input>-flight-path/gamma-rad</input>
    </summer>
    <pid name="pncag/pitch/h-err-int">
      <input>pncag/pitch/h-err-m</input><kp>0</kp><ki>pncag/gain/k-hi</ki><kd>0</kd>
      <trigger>pncag/aw/h</trigger>
    </pid>
    <fcs_function name="pncag/pitch/a-des-mps2">
      <function><sum>
        <property>pncag/a/v-mps2</property>
        <product><property>pncag/gain/k-h</property><property>pncag/pitch/h-err-m</property></product>
        <product><property>pncag/gain/k-gamma</property><property>pncag/v/v-mps</property><property>pncag/pitch/gamma-err-rad</property></product>
        <property>pncag/pitch/h-err-int</property>
      </sum></function>
    </fcs_function>
    <fcs_function name="pncag/pitch/n-cmd-raw">
      <function><quotient><sum>
        <cos><property>flight-path/gamma-rad</property></cos>
        <quotient><property>pncag/pitch/a-des-mps2</property><value>9.80665</value></quotient>
      </sum><cos><property>attitude/phi-rad</property></cos></quotient></function>
    </fcs_function>
    <pure_gain name="pncag/pitch/n-cmd">
      <input>pncag/pitch/n-cmd-raw</input><gain>1</gain>
      <clipto><min>pncag/lim/n-min</min><max>pncag/lim/n-max</max></clipto>
    </pure_gain>
    <fcs_function name="pncag/sat/load-factor">
      <function><or>
        <lt><property>pncag/pitch/n-cmd-raw</property><property>pncag/lim/n-min</property></lt>
        <gt><property>pncag/pitch/n-cmd-raw</property><property>pncag/lim/n-max</property></gt>
      </or></function>
    </fcs_function>
    <fcs_function name="pncag/pitch/q-cmd-rad_sec">
      <function><product><quotient><value>9.80665</value><property>pncag/v/v-mps</property></quotient><difference>
        <property>pncag/pitch/n-cmd</property>
        <product><cos><property>flight-path/gamma-rad</property></cos><cos><property>attitude/phi-rad</property></cos></product>
      </difference></product></function>
    </fcs_function>
    <summer name="pncag/pitch/q-err-rad_sec">
      <input>pncag/pitch/q-cmd-rad_sec</input><input>-velocities/q-aero-rad_sec</input>
    </summer>
    <pid name="pncag/pitch/pi">
      <input>pncag/pitch/q-err-rad_sec</input>
      <kp>pncag/gain/q-kp</kp><ki>pncag/gain/q-ki</ki><kd>0</kd>
      <trigger>pncag/aw/elevator</trigger>
    </pid>
    <fcs_function name="pncag/pitch/elevator-inc-raw">
      <function><sum>
        <product><value>-1</value><sum>
          <product><property>pncag/gain/q-ff</property><property>pncag/pitch/q-cmd-rad_sec</property></product>
          <property>pncag/pitch/pi</property>
        </sum></product>
        <property>pncag/dist/elevator</property>
      </sum></function>
    </fcs_function>
    <pure_gain name="pncag/pitch/elevator-inc">
      <input>pncag/pitch/elevator-inc-raw</input><gain>1</gain>
      <clipto><min>-pncag/lim/elevator-inc</min><max>pncag/lim/elevator-inc</max></clipto>
      <output>fcs/elevator-cmd-norm</output>
    </pure_gain>
    <fcs_function name="pncag/sat/elevator">
      <function><gt><abs><property>pncag/pitch/elevator-inc-raw</property></abs><property>pncag/lim/elevator-inc</property></gt></function>
    </fcs_function>
    <fcs_function name="pncag/aw/elevator">
      <function><and><property>pncag/sat/elevator</property><lt><product>
        <property>pncag/pitch/elevator-inc-raw</property><property>pncag/gain/q-ki</property><property>pncag/pitch/q-err-rad_sec</property>
      </product><value>0</value></lt></and></function>
    </fcs_function>
    <fcs_function name="pncag/aw/h">
      <function><or>
        <and><gt><property>pncag/pitch/n-cmd-raw</property><property>pncag/lim/n-max</property></gt>
             <gt><property>pncag/pitch/h-err-m</property><value>0</value></gt></and>
        <and><lt><property>pncag/pitch/n-cmd-raw</property><property>pncag/lim/n-min</property></lt>
             <lt><property>pncag/pitch/h-err-m</property><value>0</value></lt></and>
        <property>pncag/aw/elevator</property>
      </or></function>
    </fcs_function>
  </channel>

  <channel name="pncag yaw" execute="pncag/engaged">
    <pid name="pncag/yaw/pi">
      <input>aero/beta-rad</input>
      <kp>pncag/gain/beta-kp</kp><ki>pncag/gain/beta-ki</ki><kd>0</kd>
      <trigger>pncag/aw/rudder</trigger>
    </pid>
    <pure_gain name="pncag/yaw/rudder-inc">
      <input>pncag/yaw/pi</input><gain>1</gain>
      <clipto><min>-pncag/lim/rudder-inc</min><max>pncag/lim/rudder-inc</max></clipto>
    </pure_gain>
    <fcs_function name="pncag/sat/rudder">
      <function><gt><abs><property>pncag/yaw/pi</property></abs><property>pncag/lim/rudder-inc</property></gt></function>
    </fcs_function>
    <fcs_function name="pncag/aw/rudder">
      <function><and><property>pncag/sat/rudder</property><gt><product>
        <property>pncag/yaw/pi</property><property>pncag/gain/beta-ki</property><property>aero/beta-rad</property>
      </product><value>0</value></gt></and></function>
    </fcs_function>
    <summer name="pncag/yaw/rudder">
      <input>pncag/trim/rudder</input><input>pncag/yaw/rudder-inc</input>
      <output>fcs/rudder-cmd-norm</output>
    </summer>
  </channel>

  <channel name="pncag speed" execute="pncag/engaged">
    <pid name="pncag/speed/along-int">
      <input>pncag/a/along-mps2</input><kp>0</kp><ki>1</ki><kd>0</kd>
    </pid>
    <summer name="pncag/speed/ref-raw-mps">
      <input>pncag/ref/speed-base-mps</input><input>pncag/speed/along-int</input>
    </summer>
    <pure_gain name="pncag/speed/ref-mps">
      <input>pncag/speed/ref-raw-mps</input><gain>1</gain>
      <clipto><min>pncag/lim/speed-ref-min-mps</min><max>pncag/lim/speed-ref-max-mps</max></clipto>
    </pure_gain>
    <summer name="pncag/speed/err-mps">
      <input>pncag/speed/ref-mps</input><input>-pncag/v/tas-mps</input>
    </summer>
    <pid name="pncag/speed/pi">
      <input>pncag/speed/err-mps</input>
      <kp>pncag/gain/v-kp</kp><ki>pncag/gain/v-ki</ki><kd>0</kd>
      <trigger>pncag/sat/throttle</trigger>
    </pid>
    <summer name="pncag/speed/throttle-raw">
      <input>pncag/trim/throttle</input><input>pncag/speed/pi</input>
    </summer>
    <pure_gain name="pncag/speed/throttle">
      <input>pncag/speed/throttle-raw</input><gain>1</gain>
      <clipto><min>pncag/lim/throttle-min</min><max>pncag/lim/throttle-max</max></clipto>
    </pure_gain>
    <!-- anti-windup: hold only while the error pushes further into the limit -->
    <fcs_function name="pncag/sat/throttle">
      <function><or>
        <and><gt><property>pncag/speed/throttle-raw</property><property>pncag/lim/throttle-max</property></gt>
             <gt><property>pncag/speed/err-mps</property><value>0</value></gt></and>
        <and><lt><property>pncag/speed/throttle-raw</property><property>pncag/lim/throttle-min</property></lt>
             <lt><property>pncag/speed/err-mps</property><value>0</value></lt></and>
      </or></function>
    </fcs_function>
  </channel>

</system>
