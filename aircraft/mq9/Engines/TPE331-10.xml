<?xml version="1.0"?>
<!--
  Honeywell TPE331-10 turboprop of the pncag_fdm MQ-9A-class model (aircraft/mq9/mq9.xml), JSBSim's
  FGTurboProp engine, written for this project.

  Shaft power: 900 shp (671 kW) at sea level, the USAF figure ("a 900-horsepower turbo-prop engine",
  USAF press release 14 Sep 2006; 900 hp in the Wikipedia specifications); GA-ASI quotes 950 shp.
  Altitude lapse: P / P0 = (rho / rho0)^0.7, Anderson, Aircraft Performance and Design (1999),
  eq. 3.36 for a typical turboprop (power roughly independent of flight speed, ibid.). The TPE331 is a
  single-shaft engine run at constant speed (the propeller governor sets the blade angle, the fuel flow
  sets the power).
  Throttle: power = 900 shp x lapse x (0.061 + 0.939 throttle), flight idle 55 shp (6 %, estimate),
  linear in the throttle (the fuel control of a constant-speed turboprop sets the power). The power is
  computed in EnginePowerVC from the throttle position, and the EnginePowerRPM_N1 table is flat: every
  trim ends with FGTurboProp resetting N1 to idle (FGTurboProp::Calculate, phase tpTrim -> tpRun), which
  would cut the power of a trimmed aircraft to idle for the first seconds of every run if the power
  followed N1. So the TPE331's fuel-control lag (about a second) is not modelled: the power follows the
  throttle at once, and the propeller's rpm dynamics are the only propulsion lag.
  PSFC 0.56 lb/(shp h) at full power: a typical figure for the TPE331-10 class, not verified with the
  search tool (it only sets the fuel burn, negligible over the project's runs of at most 20 min).
  Power below the governed speed: the EnginePowerRPM_N1 table ramps from 2 % at 0 rpm to full power at
  1,800 propeller rpm (37,570 engine rpm; a single-shaft engine's power falls with its speed). This keeps
  JSBSim's propulsion steady-state iteration (0.5 s steps) from flinging a propeller that starts at 0 rpm
  (a fresh FDM) far past its speed.
  ITT table: required by FGTurboProp, representative values only (no effect on the dynamics).
-->
<turboprop_engine name="TPE331-10">
  <idlen1>                       70.0   </idlen1>  <!-- N1 is only an indication here -->
  <maxn1>                       100.0   </maxn1>
  <maxpower unit="HP">          900.0   </maxpower>
  <psfc unit="LBS/HR/HP">         0.56  </psfc>
  <n1idle_max_delay>              1.0   </n1idle_max_delay>
  <maxstartingtime>              20     </maxstartingtime>
  <startern1>                    20     </startern1>
  <itt_delay>                     0.05  </itt_delay>
  <betarangeend>                  0     </betarangeend>
  <reversemaxpower>               0     </reversemaxpower>

  <function name="EnginePowerVC">
    <description> Fraction of the 900 shp: lapse (rho/rho0)^0.7 (Anderson eq. 3.36) x throttle law </description>
    <product>
      <pow>
        <property>atmosphere/sigma</property>
        <value>0.7</value>
      </pow>
      <sum>
        <value>0.061</value>
        <product>
          <value>0.939</value>
          <property>fcs/throttle-pos-norm[0]</property>
        </product>
      </sum>
    </product>
  </function>

  <table name="EnginePowerRPM_N1" type="internal">
    <description> Shaft power, hp, at full throttle at sea level, by engine rpm (rows) and N1 % (columns):
                  900 hp at and above 1,800 propeller rpm whenever the engine runs (N1 above 20 %; N1 is
                  only an indication here), 18 hp at 0 rpm; EnginePowerVC scales it </description>
    <tableData>
                 0     15     20    110
           0     0      0     18     18
       37570     0      0    900    900
       50000     0      0    900    900
    </tableData>
  </table>

  <table name="CombustionEfficiency_N1" type="internal">
    <description> Flat: the fuel flow is PSFC x power at every N1 </description>
    <tableData>
        0     1.0
      110     1.0
    </tableData>
  </table>

  <table name="ITT_N1" type="internal">
    <description> Inter-turbine temperature, deg C, by N1 and engine state (0 off, 1 running) </description>
    <tableData>
              0     1
        0     0     0
       20   100   100
       70   180   540
      100   280   700
    </tableData>
  </table>

</turboprop_engine>
