<?xml version="1.0"?>
<!--
  MQ-9A-class medium-altitude long-endurance (MALE) UAV for pncag_fdm, written for this project from
  public figures and textbook methods (no other JSBSim model's file was used). It is a "class" model:
  the manufacturer publishes no aerodynamic data, so every coefficient is an estimate by a cited method.

  Sources ([n] in the comments below):
   [1] USAF MQ-9A Reaper fact sheet figures as reported by CBS News, 2023 (cbsnews.com, "What is a Reaper
       drone?"): wingspan 66 ft, length 36 ft, ceiling 50,000 ft, range 1,150 mi.
   [2] USAF press release, 14 Sep 2006 (AFPN, "Reaper" name; copy on defensereview.com): 900-horsepower
       turboprop, 14 h endurance fully loaded, about three times the MQ-1's cruise speed.
   [3] DSIAC, 12 May 2017 ("Air Force to retire MQ-1 Predator"): cruise about 230 mph, ceiling 50,000 ft,
       payload 3,750 lb.
   [4] GA-ASI figures as quoted by superavionics.com (MQ-9A): 240 KTAS, 50,000 ft, 27 h, payload 3,850 lb
       of which 3,000 lb external.
   [5] Wikipedia "General Atomics MQ-9 Reaper" specifications, as quoted in the README of
       github.com/Op-RedFlag/MQ-9 (2016; only its README was read): length 36 ft 1 in, span 65 ft 7 in,
       height 12 ft 6 in, empty 4,901 lb, max take-off 10,494 lb, fuel 4,000 lb, internal payload 800 lb,
       Honeywell TPE331-10 900 hp, max speed 260 kn, cruise 169 kn.
   [6] Aeromatic++ sample input utils/aeromatic++/samples/MQ9-Reaper.param (JSBSim repository, 2022):
       wing area 257.283 ft2, dihedral 2 deg, propeller diameter 8 ft (inputs only, not a model).
   [7] Raymer, Aircraft Design: A Conceptual Approach (AIAA, 5th/6th ed.): ch. 12 lift-curve slope
       (DATCOM form, eq. 12.6), Oswald factor of a straight wing (eq. 12.48), equivalent skin friction
       (Table 12.3), wetted areas (sec. 7.9); Table 6.4 tail volume coefficients; sec. 6.4 tail arm;
       ch. 16 fuselage pitching moment (K_fus) and static margin.
   [8] Nelson, Flight Stability and Automatic Control (2nd ed., 1998), ch. 2, 3, 5: tail contributions
       to Cm_alpha, Cm_q, Cm_alphadot, CY_beta, Cn_beta, Cn_r; wing Cl_p, Cl_r, Cn_p; aileron strip
       integral for Cl_da; control effectiveness tau (Fig. 2.21).
   [9] Roskam radii of gyration, as tabulated by Aeromatic++ (utils/aeromatic++/AeroLightGA.cpp, Light
       GA single engine: Rx 0.27, Ry 0.36, Rz 0.42; formula of Aircraft.cpp: I = m (R x/2)^2).
  [10] Aeromatic++ AeroLightGA.cpp typical coefficients (cross-check, and where no method is used).
  Derivation of the numbers: the comments beside them. Body axes and units are JSBSim's (structural
  frame: x aft from the nose, y right, z up, inches).
-->
<fdm_config name="mq9" version="2.0" release="ALPHA"
   xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
   xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

 <fileheader>
  <author> pncag_fdm </author>
  <filecreationdate> 2026-12-17 </filecreationdate>
  <version> 1.0 </version>
  <description> MQ-9A-class MALE UAV (TPE331-10 turboprop, pusher), estimated from public data </description>
  <license>
   <licenseName>LGPL</licenseName>
   <licenseURL>http://www.gnu.org/licenses/lgpl.html</licenseURL>
  </license>
 </fileheader>

 <metrics>
   <!-- [6]; with the 66 ft span of [1] the aspect ratio is 66^2/257.3 = 16.93 -->
   <wingarea  unit="FT2">  257.30 </wingarea>
   <wingspan  unit="FT" >   66.00 </wingspan>  <!-- [1] -->
   <wing_incidence>          0.00 </wing_incidence>  <!-- design choice: the camber gives CL0 (aerodynamics) -->
   <!-- mean aerodynamic chord of a straight tapered wing, taper ratio 0.45 (assumed; Raymer [7] sec. 4.5:
        low-sweep wings use about 0.4-0.5): root 2S/(b(1+0.45)) = 5.377 ft, tip 2.420 ft,
        MAC = 2/3 c_r (1 + l + l^2)/(1 + l) = 4.085 ft, at 14.4 ft from the centreline -->
   <chord     unit="FT" >    4.085 </chord>
   <!-- tail (the Y-tail's ruddervators and ventral fin, taken as an equivalent conventional tail):
        tail arm 17.0 ft = 0.47 of the 36.1 ft length [5] (Raymer [7] sec. 6.4: 45-50 % for an aft engine);
        volume coefficients between Raymer [7] Table 6.4's sailplane (0.50, 0.02) and GA single-engine
        (0.70, 0.04) values: c_HT 0.50, c_VT 0.03 -> S_h = 0.50 x 4.085 x 257.3 / 17.0 = 30.9 ft2,
        S_v = 0.03 x 66 x 257.3 / 17.0 = 30.0 ft2 -->
   <htailarea unit="FT2">   30.90 </htailarea>
   <htailarm  unit="FT" >   17.00 </htailarm>
   <vtailarea unit="FT2">   30.00 </vtailarea>
   <vtailarm  unit="FT" >   17.00 </vtailarm>
   <!-- aerodynamic reference point: the wing-body aerodynamic centre (25 % MAC), placed at 190 in = 44 %
        of the length (the wing sits a little ahead of mid-fuselage; design choice) -->
   <location name="AERORP" unit="IN">
     <x> 190.00 </x>
     <y>   0.00 </y>
     <z>   0.00 </z>
   </location>
   <location name="EYEPOINT" unit="IN">  <!-- the nose sensor turret (unused) -->
     <x>  30.00 </x>
     <y>   0.00 </y>
     <z> -15.00 </z>
   </location>
   <location name="VRP" unit="IN">
     <x> 0 </x>
     <y> 0 </y>
     <z> 0 </z>
   </location>
 </metrics>

 <mass_balance>
   <!-- empty-aircraft inertias by Roskam's radii of gyration [9]: m = 4901/32.174 = 152.3 slug,
        Ixx = m (0.27 x 66/2)^2, Iyy = m (0.36 x 36.1/2)^2, Izz = m (0.42 x (66 + 36.1)/4)^2;
        the fuel tanks and the payload add their own point-mass inertias -->
   <ixx unit="SLUG*FT2">  12093 </ixx>
   <iyy unit="SLUG*FT2">   6432 </iyy>
   <izz unit="SLUG*FT2">  17507 </izz>
   <ixy unit="SLUG*FT2">      0 </ixy>
   <ixz unit="SLUG*FT2">      0 </ixz>
   <iyz unit="SLUG*FT2">      0 </iyz>
   <emptywt unit="LBS" >   4901 </emptywt>  <!-- [5]: 4,901 lb (2,223 kg) -->
   <!-- CG at 33 % MAC, 8 % MAC (3.9 in) behind the wing-body aerodynamic centre: with the neutral point
        20 % MAC behind it (aerodynamics, PITCH) the static margin is 12 % MAC (Raymer [7] ch. 16: a
        stable conventional aircraft flies with 5-15 %). Design choice, as no CG is published. -->
   <location name="CG" unit="IN">
     <x> 193.90 </x>
     <y>   0.00 </y>
     <z>   0.00 </z>
   </location>
   <!-- internal payload [5]: 800 lb (sensor turret, radar, avionics), placed at the CG as Aeromatic++
        places its payload, so that the CG does not move with the payload (external stores not carried) -->
   <pointmass name="internal payload">
     <weight unit="LBS"> 800 </weight>
     <location unit="IN">
       <x> 193.90 </x>
       <y>   0.00 </y>
       <z>   0.00 </z>
     </location>
   </pointmass>
 </mass_balance>

 <ground_reactions>
  <!-- retractable tricycle gear (photographs of the MQ-9A); positions are design choices: mains 21 in
       behind the CG (26 deg from the vertical through the CG at a 42 in strut height; Raymer [7] ch. 11:
       15-25 deg or more), track 110 in. Static loads at 7,701 lb: mains 3,290 lb each, nose 1,120 lb.
       Spring rates for about 4 in of static deflection, damping about 0.7 of critical. -->
  <contact type="BOGEY" name="NOSE">
   <location unit="IN">
     <x>  70.00 </x>
     <y>   0.00 </y>
     <z> -42.00 </z>
   </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <rolling_friction> 0.02 </rolling_friction>
   <spring_coeff unit="LBS/FT">       4000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">   600.00 </damping_coeff>
   <max_steer unit="DEG"> 30.00 </max_steer>
   <brake_group>NONE</brake_group>
   <retractable>1</retractable>
  </contact>
  <contact type="BOGEY" name="LEFT_MAIN">
   <location unit="IN">
     <x> 215.00 </x>
     <y> -55.00 </y>
     <z> -42.00 </z>
   </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <rolling_friction> 0.02 </rolling_friction>
   <spring_coeff unit="LBS/FT">      10000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">  1500.00 </damping_coeff>
   <max_steer unit="DEG"> 0 </max_steer>
   <brake_group>LEFT</brake_group>
   <retractable>1</retractable>
  </contact>
  <contact type="BOGEY" name="RIGHT_MAIN">
   <location unit="IN">
     <x> 215.00 </x>
     <y>  55.00 </y>
     <z> -42.00 </z>
   </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <rolling_friction> 0.02 </rolling_friction>
   <spring_coeff unit="LBS/FT">      10000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">  1500.00 </damping_coeff>
   <max_steer unit="DEG"> 0 </max_steer>
   <brake_group>RIGHT</brake_group>
   <retractable>1</retractable>
  </contact>
  <!-- structure: with the gear up the airframe still meets the ground (nose, tail, wing tips) -->
  <contact type="STRUCTURE" name="NOSE_STRUCT">
   <location unit="IN"> <x> 10.00 </x> <y> 0.00 </y> <z> -12.00 </z> </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <spring_coeff unit="LBS/FT">      20000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">  4000.00 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="TAIL_STRUCT">
   <location unit="IN"> <x> 400.00 </x> <y> 0.00 </y> <z> -24.00 </z> </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <spring_coeff unit="LBS/FT">      20000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">  4000.00 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="LEFT_WINGTIP">
   <location unit="IN"> <x> 200.00 </x> <y> -396.00 </y> <z> 14.00 </z> </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <spring_coeff unit="LBS/FT">      10000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">  2000.00 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="RIGHT_WINGTIP">
   <location unit="IN"> <x> 200.00 </x> <y> 396.00 </y> <z> 14.00 </z> </location>
   <static_friction>  0.80 </static_friction>
   <dynamic_friction> 0.50 </dynamic_friction>
   <spring_coeff unit="LBS/FT">      10000.00 </spring_coeff>
   <damping_coeff unit="LBS/FT/SEC">  2000.00 </damping_coeff>
  </contact>
 </ground_reactions>

 <propulsion>
  <!-- one Honeywell TPE331-10 [2][5] driving a pusher propeller at the tail; the thrust line passes
       through the CG height (design choice: no throttle-pitch coupling). JSBSim's trim runs FGTurboProp
       with zero power in its frozen-time steps, so the trim does not see the propeller's torque (about
       900 lb ft at cruise): the autopilot's roll integrator takes up the 0.003 rad of aileron within
       about 2 s of the start, with 0.05 deg of bank (measured at 100 m/s, 5490 m) -->
  <engine file="TPE331-10">
   <location unit="IN">
     <x> 400.00 </x>
     <y>   0.00 </y>
     <z>   0.00 </z>
   </location>
   <orient unit="DEG">
     <pitch> 0.00 </pitch>
     <roll>  0.00 </roll>
     <yaw>   0.00 </yaw>
   </orient>
   <feed>0</feed>
   <feed>1</feed>
   <thruster file="mq9_propeller">
    <location unit="IN">
      <x> 433.00 </x>
      <y>   0.00 </y>
      <z>   0.00 </z>
    </location>
    <orient unit="DEG">
      <pitch> 0.00 </pitch>
      <roll>  0.00 </roll>
      <yaw>   0.00 </yaw>
    </orient>
    <sense> 1 </sense>
   </thruster>
  </engine>
  <!-- fuel [5]: 4,000 lb (1,814 kg) in two wing tanks near the CG (design choice for the location: the
       CG does not move as fuel burns); the model starts at half fuel, a mid-mission weight:
       4,901 + 800 + 2,000 = 7,701 lb (3,493 kg), 73 % of the 10,494 lb maximum take-off weight [5] -->
  <tank type="FUEL" number="0">
     <location unit="IN">
       <x> 193.90 </x>
       <y> -60.00 </y>
       <z>   0.00 </z>
     </location>
     <capacity unit="LBS"> 2000.00 </capacity>
     <contents unit="LBS"> 1000.00 </contents>
  </tank>
  <tank type="FUEL" number="1">
     <location unit="IN">
       <x> 193.90 </x>
       <y>  60.00 </y>
       <z>   0.00 </z>
     </location>
     <capacity unit="LBS"> 2000.00 </capacity>
     <contents unit="LBS"> 1000.00 </contents>
  </tank>
 </propulsion>

 <!--
   Flight controls: direct surface commands as on the wheel's A4 (the interface aircraft/pncag_autopilot.xml
   drives: fcs/elevator-cmd-norm, fcs/aileron-cmd-norm, fcs/rudder-cmd-norm and the trim commands the
   JSBSim trim moves; throttle: no channel, fcs/throttle-pos-norm = fcs/throttle-cmd-norm). The MQ-9's
   own flight-control computer is not modelled apart from a yaw damper. Surface travels are design
   choices (no published figures): elevator (ruddervators in pitch) and rudder +-20 deg, ailerons +-15 deg.
 -->
 <flight_control name="FCS: mq9">

  <channel name="Pitch">
   <summer name="Pitch Trim Sum">
      <input>fcs/elevator-cmd-norm</input>
      <input>fcs/pitch-trim-cmd-norm</input>
      <clipto>
        <min> -1 </min>
        <max>  1 </max>
      </clipto>
   </summer>
   <aerosurface_scale name="Elevator Control">
      <input>fcs/pitch-trim-sum</input>
      <range>
        <min> -0.35 </min>
        <max>  0.35 </max>
      </range>
      <output>fcs/elevator-pos-rad</output>
   </aerosurface_scale>
  </channel>

  <channel name="Roll">
   <summer name="Roll Trim Sum">
      <input>fcs/aileron-cmd-norm</input>
      <input>fcs/roll-trim-cmd-norm</input>
      <clipto>
        <min> -1 </min>
        <max>  1 </max>
      </clipto>
   </summer>
   <aerosurface_scale name="Left Aileron Control">
      <input>fcs/roll-trim-sum</input>
      <range>
        <min> -0.26 </min>
        <max>  0.26 </max>
      </range>
      <output>fcs/left-aileron-pos-rad</output>
   </aerosurface_scale>
   <aerosurface_scale name="Right Aileron Control">
      <input>fcs/roll-trim-sum</input>
      <range>
        <min> -0.26 </min>
        <max>  0.26 </max>
      </range>
      <output>fcs/right-aileron-pos-rad</output>
   </aerosurface_scale>
  </channel>

  <channel name="Yaw">
   <!-- yaw damper: washed-out yaw rate (1 s time constant, so a steady turn is not opposed) to rudder,
        3.0 per rad/s, limited to +-0.2 of travel (design choice: Cn = -0.0475 x 0.35 x 3.0 = -0.050 per rad/s,
        6-10 times the airframe's own Cn_r damping over 70-115 m/s; without it the Dutch roll, excited by
        the adverse yaw of Cn_p = -CL/8 at low speed, shows in the turn-tracking test at 70 m/s) -->
   <washout_filter name="Yaw Damper Washout">
      <input>velocities/r-aero-rad_sec</input>
      <c1> 1.0 </c1>
   </washout_filter>
   <pure_gain name="Yaw Damper">
      <input>fcs/yaw-damper-washout</input>
      <gain> 3.0 </gain>
      <clipto>
        <min> -0.2 </min>
        <max>  0.2 </max>
      </clipto>
   </pure_gain>
   <summer name="Rudder Sum">
      <input>fcs/rudder-cmd-norm</input>
      <input>fcs/yaw-trim-cmd-norm</input>
      <input>fcs/yaw-damper</input>
      <clipto>
        <min> -1 </min>
        <max>  1 </max>
      </clipto>
   </summer>
   <aerosurface_scale name="Rudder Control">
      <input>fcs/rudder-sum</input>
      <range>
        <min> -0.35 </min>
        <max>  0.35 </max>
      </range>
      <output>fcs/rudder-pos-rad</output>
   </aerosurface_scale>
  </channel>

  <channel name="Propeller governor">
   <!-- The TPE331 turns its propeller at a constant speed: the governor sets the blade angle, the fuel
        control the power. Modelled as the blade angle that absorbs the engine's power at 2,000 rpm,
        beta(J, Cp), J = u / (n D) and Cp = P / (rho n^3 D^5) at n = 33.33 rev/s, D = 8 ft: the inverse of
        the propeller's C_POWER table (scripts/mq9_propeller_tables.py). Stateless, so the trim and
        JSBSim's propulsion steady-state iteration stay well posed (see Engines/mq9_propeller.xml); the
        propeller's own rpm dynamics absorb the schedule's interpolation error: the rpm
        measured after a trim stays within 2,001-2,014 over the trim envelope (the schedule's power error
        reaches 22 % only in stalled corners of the table that the envelope does not reach) -->
   <fcs_function name="fcs/prop-advance-ratio-governed">
     <function>
       <quotient>
         <property>velocities/u-aero-fps</property>
         <value> 266.67 </value>  <!-- n D = 33.33 rev/s x 8 ft -->
       </quotient>
     </function>
   </fcs_function>
   <fcs_function name="fcs/prop-cp-required">
     <!-- the engine's power from its own power fraction (Engines/TPE331-10.xml EnginePowerVC), not from
          propulsion/engine[0]/power-hp, which FGTurboProp zeroes during the trim's frozen-time runs -->
     <function>
       <quotient>
         <product>
           <property>propulsion/engine[0]/EnginePowerVC</property>
           <value> 4.0788e-4 </value>  <!-- 900 hp x 550 / (n^3 D^5) = 900 x 550 / (37037 x 32768) -->
         </product>
         <property>atmosphere/rho-slugs_ft3</property>
       </quotient>
     </function>
   </fcs_function>
   <fcs_function name="fcs/prop-blade-angle-deg">
     <function>
       <table>
         <independentVar lookup="row">fcs/prop-advance-ratio-governed</independentVar>
         <independentVar lookup="column">fcs/prop-cp-required</independentVar>
         <tableData>
              0.00   0.02   0.05   0.08   0.11   0.14   0.17   0.20   0.23   0.26   0.30   0.35   0.40
       0.0   10.00  10.00  12.65  18.54  24.37  31.12  35.49  38.54  41.76  45.16  50.51  58.85  60.00
       0.2   10.00  10.00  12.51  17.76  22.62  28.34  35.33  38.70  41.71  44.49  48.78  54.71  60.00
       0.4   10.00  10.00  13.82  17.90  21.72  25.75  31.51  38.82  42.23  45.03  48.63  53.55  59.00
       0.6   10.00  12.39  16.39  19.74  22.52  25.28  28.26  32.66  42.32  45.89  49.16  53.49  58.14
       0.8   14.62  16.69  19.67  22.17  24.61  26.77  28.88  31.09  33.44  45.67  50.11  53.90  57.97
       1.0   19.30  20.86  23.02  25.15  27.02  28.89  30.68  32.35  34.02  35.85  38.61  54.43  58.17
       1.2   23.51  24.77  26.45  28.10  29.75  31.25  32.73  34.21  35.63  36.98  38.79  41.85  58.23
       1.4   27.36  28.32  29.77  31.10  32.41  33.71  35.01  36.21  37.41  38.61  40.19  42.05  43.92
       1.6   30.88  31.65  32.80  33.95  35.10  36.16  37.22  38.28  39.34  40.37  41.69  43.34  44.99
       1.8   34.06  34.73  35.69  36.63  37.57  38.51  39.45  40.36  41.24  42.12  43.29  44.75  46.15
       2.0   36.92  37.48  38.31  39.14  39.98  40.76  41.54  42.32  43.10  43.88  44.92  46.16  47.39
       2.2   39.57  40.06  40.75  41.45  42.14  42.84  43.54  44.23  44.93  45.59  46.47  47.57  48.67
       2.4   41.92  42.34  42.96  43.58  44.20  44.83  45.43  46.02  46.61  47.20  47.99  48.97  49.95
       2.6   44.10  44.47  45.03  45.56  46.09  46.62  47.15  47.68  48.21  48.74  49.45  50.32  51.16
       2.8   46.07  46.39  46.87  47.35  47.82  48.30  48.78  49.26  49.74  50.21  50.82  51.58  52.34
       3.0   47.87  48.15  48.59  49.02  49.45  49.88  50.30  50.72  51.13  51.54  52.09  52.78  53.47
       3.4   51.04  51.27  51.61  51.95  52.29  52.63  52.98  53.32  53.66  54.00  54.46  55.03  55.57
         </tableData>
       </table>
     </function>
     <output>propulsion/engine[0]/blade-angle</output>
   </fcs_function>
  </channel>

  <channel name="Landing Gear">
   <kinematic name="Gear Control">
     <input>gear/gear-cmd-norm</input>
     <traverse>
       <setting>
          <position> 0 </position>
          <time>     0 </time>
       </setting>
       <setting>
          <position> 1 </position>
          <time>     8 </time>
       </setting>
     </traverse>
     <output>gear/gear-pos-norm</output>
   </kinematic>
  </channel>

 </flight_control>

 <!--
   Aerodynamics. Coefficients per radian (rates non-dimensional: p b/2V, q c/2V, r b/2V), about the
   AERORP; JSBSim moves the forces to the CG.
   Lift-curve slope, Raymer [7] eq. 12.6 (DATCOM) at M 0.3, airfoil efficiency 0.95, no sweep:
     2 pi A / (2 + sqrt(4 + A^2 beta^2 / eta^2)) = 5.564 /rad for A = 16.93; times (S_exp/S) F, capped at
     0.98 as Raymer advises: wing-body 5.453 /rad.
   Tail: aspect ratio 4 (assumed) -> a_t = 3.874 /rad (same formula); downwash de/da = 2 a_w/(pi A) = 0.205;
     tail efficiency 0.9; V_H = 0.50 (metrics) -> tail lift slope a_t 0.9 (S_h/S)(1 - de/da) = 0.333;
     airplane CL_alpha = 5.786 /rad.
 -->
 <aerodynamics>

  <!-- the alpha range of JSBSim's trim (FGTrimAxis tAlpha; default -5 to 20 deg): it needs a sign change
       of wdot between the ends, and beyond CL_max at 12 deg the lift falls again, so the trim declared
       "wdot doesn't appear to be trimmable" below about 62 m/s at 5490 m (alpha 7.5 deg) -->
  <alphalimits unit="DEG">
    <min> -8.0 </min>
    <max> 12.0 </max>
  </alphalimits>

  <axis name="LIFT">
    <function name="aero/force/Lift_alpha">
      <description>Lift due to alpha, with the stall break</description>
      <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <!-- linear part: CL = 0.35 + 5.786 alpha (0.1010 /deg), CL0 0.35 from a zero-lift angle of
                 -3.5 deg (a cambered high-lift section, e.g. NACA 4415: about -4 deg, Abbott and von
                 Doenhoff) at zero incidence; CL_max 1.40 at 12 deg (Aeromatic++ [10] Light GA: 1.40);
                 then a stall break to 1.05 at 16 deg and a flat post-stall plateau -->
            <tableData>
               -90.0  0.000
               -30.0 -0.500
               -16.0 -0.550
               -12.0 -0.700
                -8.0 -0.458
                 0.0  0.350
                 8.0  1.158
                10.0  1.330
                11.0  1.385
                12.0  1.400
                13.0  1.370
                14.0  1.250
                16.0  1.050
                20.0  0.950
                30.0  0.900
                45.0  0.800
                60.0  0.600
                90.0  0.000
            </tableData>
          </table>
      </product>
    </function>
    <function name="aero/force/Lift_elevator">
       <description>Lift due to elevator: a_t 0.9 (S_h/S) tau_e = 0.209 /rad, tau_e 0.5 for a 30 % chord
                    ruddervator (Nelson [8] Fig. 2.21); Aeromatic++ [10]: 0.2</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>fcs/elevator-pos-rad</property>
           <value> 0.209 </value>
       </product>
    </function>
    <function name="aero/force/Lift_pitch_rate">
       <description>CL_q = 2 a_t 0.9 V_H = 3.49 (Nelson [8])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>aero/ci2vel</property>
           <property>velocities/q-aero-rad_sec</property>
           <value> 3.49 </value>
       </product>
    </function>
    <function name="aero/force/Lift_alpha_rate">
       <description>CL_alphadot = CL_q de/da = 0.71 (Nelson [8])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>aero/ci2vel</property>
           <property>aero/alphadot-rad_sec</property>
           <value> 0.71 </value>
       </product>
    </function>
  </axis>

  <axis name="DRAG">
    <function name="aero/force/Drag_basic">
       <description>CD0 by the equivalent skin-friction method, Raymer [7] Table 12.3 (light aircraft,
          single engine, Cf_e 0.0055) on a wetted area of 910 ft2 (sec. 7.9: wing S_exp (1.977 + 0.52 t/c)
          = 241.2 x 2.055 = 496 ft2 at t/c 0.15; tail 60.9 x 2.04 = 124 ft2; fuselage
          3.4 (A_top + A_side)/2 = 290 ft2 for a 36.1 ft body 3.0 ft wide and 3.3 ft deep, assumed):
          0.0194, plus the nose sensor turret (D/q about 0.65 ft2, a 0.5 m ball): CD0 = 0.022
          (Aeromatic++ [10] Light GA: 0.024)</description>
       <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <value> 0.022 </value>
       </product>
    </function>
    <function name="aero/force/Drag_induced">
       <description>K CL^2, K = 1/(pi A e) = 0.0318 with Raymer's [7] straight-wing Oswald factor
          e = 1.78 (1 - 0.045 A^0.68) - 0.64 = 0.592 at A = 16.93</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>aero/cl-squared</property>
           <value> 0.0318 </value>
       </product>
    </function>
    <function name="aero/force/Drag_stall">
       <description>Separated-flow drag beyond the stall (flat plate CD about 1.3 sin^2 of alpha near
          90 deg; estimate)</description>
       <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <tableData>
              -90.0  1.300
              -30.0  0.400
              -16.0  0.080
              -12.0  0.000
               12.0  0.000
               14.0  0.030
               16.0  0.080
               20.0  0.180
               30.0  0.420
               45.0  0.800
               60.0  1.100
               90.0  1.300
            </tableData>
          </table>
       </product>
    </function>
    <function name="aero/force/Drag_mach">
       <description>Compressibility drag rise above Mcrit 0.70 (Aeromatic++ [10] Light GA Mcrit 0.70); the
          MQ-9 flies below Mach 0.45</description>
       <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar lookup="row">velocities/mach</independentVar>
            <tableData>
                0.00  0.000
                0.70  0.000
                0.80  0.015
                0.90  0.060
                1.00  0.120
            </tableData>
          </table>
       </product>
    </function>
    <function name="aero/force/Drag_beta">
       <description>Drag due to sideslip, 0.2 |beta| (Aeromatic++ [10])</description>
       <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/mag-beta-rad</property>
          <value> 0.20 </value>
       </product>
    </function>
    <function name="aero/force/Drag_elevator">
       <description>Drag due to elevator, 0.04 |de| (Aeromatic++ [10])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>fcs/mag-elevator-pos-rad</property>
           <value> 0.04 </value>
       </product>
    </function>
    <function name="aero/force/Drag_gear">
       <description>Extended gear: three wheels with struts, about 0.015 (Raymer [7] ch. 12 component
          buildup for wheels and struts of this size; estimate)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>gear/gear-pos-norm</property>
           <value> 0.015 </value>
       </product>
    </function>
  </axis>

  <axis name="SIDE">
    <function name="aero/force/Side_beta">
       <description>CY_beta = -a_v (S_v/S) eta_v (1 + ds/db) - 0.05 = -0.418: vertical-tail lift slope
          a_v 3.0 /rad (low aspect ratio fin, assumed), eta_v (1 + ds/db) = 0.724 + 3.06 (S_v/S)/2
          + 0.009 A = 1.055 (Nelson [8] ch. 5), fuselage -0.05 (estimate)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>aero/beta-rad</property>
           <value> -0.418 </value>
       </product>
    </function>
    <function name="aero/force/Side_rudder">
       <description>CY_dr = a_v (S_v/S) tau_r 1.055 = 0.184 /rad, tau_r 0.5 (Nelson [8])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>fcs/rudder-pos-rad</property>
           <value> 0.184 </value>
       </product>
    </function>
  </axis>

  <axis name="ROLL">
    <function name="aero/moment/Roll_beta">
       <description>Cl_beta = -(a_w Gamma / 6)(1 + 2 l)/(1 + l) - a_v (S_v/S)(z_v/b) 1.055 = -0.053 /rad:
          dihedral 2 deg [6], fin centre of pressure 2 ft above the CG (strip theory, Nelson [8])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>aero/beta-rad</property>
           <value> -0.053 </value>
       </product>
    </function>
    <function name="aero/moment/Roll_damp">
       <description>Cl_p = -(a_w/12)(1 + 3 l)/(1 + l) = -0.736 (strip theory, Nelson [8])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>aero/bi2vel</property>
           <property>velocities/p-aero-rad_sec</property>
           <value> -0.736 </value>
       </product>
    </function>
    <function name="aero/moment/Roll_yaw">
       <description>Cl_r = CL/4 (wing, Nelson [8]), CL from the lift table</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>aero/bi2vel</property>
           <property>velocities/r-aero-rad_sec</property>
           <table>
             <independentVar lookup="row">aero/alpha-deg</independentVar>
             <tableData>
               -8.0  -0.115
                0.0   0.088
               12.0   0.350
               20.0   0.238
             </tableData>
           </table>
       </product>
    </function>
    <function name="aero/moment/Roll_aileron">
       <description>Cl_da = 2 a_w tau_a / (S b) x integral of c(y) y dy over the ailerons (0.55-0.95 of the
          semispan, assumed) = 0.293 /rad, tau_a 0.45 for a 25 % chord aileron (Nelson [8] ch. 5; Aeromatic++
          [10] Light GA 0.17)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>fcs/left-aileron-pos-rad</property>
           <value> 0.293 </value>
       </product>
    </function>
    <function name="aero/moment/Roll_rudder">
       <description>Cl_dr = CY_dr z_v / b = 0.0056 (fin centre of pressure 2 ft above the CG)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>fcs/rudder-pos-rad</property>
           <value> 0.0056 </value>
       </product>
    </function>
  </axis>

  <axis name="PITCH">
    <!-- about the wing-body aerodynamic centre: Cm_alpha = -a_t 0.9 V_H (1 - de/da) + Cm_alpha,fus
         = -1.386 + 0.213 = -1.173 /rad (Nelson [8]; fuselage K_fus w^2 L / (S c) per deg with K_fus 0.012
         for the wing at 44 % of the length, Raymer [7] ch. 16); neutral point 1.173/5.786 = 20 % MAC behind
         the AERORP, so 12 % MAC static margin at the CG. Cm0 -0.015 trims the elevator near zero at the
         cruise CL 0.45: 0 = Cm0 + Cm_alpha (0.45 - 0.35)/5.786 + 0.45 x 0.08 -->
    <function name="aero/moment/Pitch_basic">
       <description>Cm0 + Cm_alpha alpha, with the post-stall nose-down break</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/cbarw-ft</property>
           <table>
             <independentVar lookup="row">aero/alpha-rad</independentVar>
             <tableData>
               -1.571   1.000
               -0.524   0.300
               -0.209   0.230
                0.000  -0.015
                0.209  -0.260
                0.244  -0.316
                0.279  -0.377
                0.349  -0.490
                0.524  -0.720
                1.571  -1.200
             </tableData>
           </table>
       </product>
    </function>
    <function name="aero/moment/Pitch_elevator">
       <description>Cm_de = -a_t 0.9 V_H tau_e = -0.872 /rad (Nelson [8]; Aeromatic++ [10] -1.1)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/cbarw-ft</property>
           <property>fcs/elevator-pos-rad</property>
           <value> -0.872 </value>
       </product>
    </function>
    <function name="aero/moment/Pitch_damp">
       <description>Cm_q = -2 a_t 0.9 V_H (l_t/c) x 1.1 = -15.96 (tail, Nelson [8]; +10 % for wing and
          fuselage; Aeromatic++ [10] Light GA -12)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/cbarw-ft</property>
           <property>aero/ci2vel</property>
           <property>velocities/q-aero-rad_sec</property>
           <value> -15.96 </value>
       </product>
    </function>
    <function name="aero/moment/Pitch_alphadot">
       <description>Cm_alphadot = -2 a_t 0.9 V_H (l_t/c) de/da = -2.98 (Nelson [8])</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/cbarw-ft</property>
           <property>aero/ci2vel</property>
           <property>aero/alphadot-rad_sec</property>
           <value> -2.98 </value>
       </product>
    </function>
    <function name="aero/moment/Pitch_propeller_gyro_correction">
       <description>Not aerodynamic: corrects the propeller's gyroscopic moment. JSBSim gives a propeller
          one inertia for its rpm dynamics and its angular momentum; Engines/mq9_propeller.xml carries the
          64 slug ft2 of the propeller and the TPE331 rotor referred through the gearbox (right for the rpm
          dynamics), whose angular momentum is that of 15.7 slug ft2 at propeller speed. JSBSim's gyroscopic
          pitch moment is -64 omega r (measured: moments/m-prop-lbsft); this adds (64 - 15.7) omega r,
          omega = rpm x 2 pi / 60: 48.3 x 0.10472 = 5.058 lb ft s per rpm and rad/s</description>
       <product>
           <property>propulsion/engine[0]/propeller-rpm</property>
           <property>velocities/ri-rad_sec</property>
           <value> 5.058 </value>
       </product>
    </function>
  </axis>

  <axis name="YAW">
    <function name="aero/moment/Yaw_beta">
       <description>Cn_beta = V_v a_v 1.055 - fuselage = 0.0950 - 0.0108 = 0.084 /rad: V_v = 0.030; fuselage
          -k_N (S_side/S)(L/b) with k_N 0.001 /deg and a side area of 89 ft2 (Nelson [8] ch. 5;
          Aeromatic++ [10] 0.12)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>aero/beta-rad</property>
           <value> 0.084 </value>
       </product>
    </function>
    <function name="aero/moment/Yaw_damp">
       <description>Cn_r = -2 eta_v V_v (l_v/b) a_v - 0.01 = -0.059 (fin, Nelson [8]; wing profile drag
          -0.01, estimate)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>aero/bi2vel</property>
           <property>velocities/r-aero-rad_sec</property>
           <value> -0.059 </value>
       </product>
    </function>
    <function name="aero/moment/Yaw_roll_rate">
       <description>Cn_p = -CL/8 (wing, Nelson [8]), CL from the lift table</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>aero/bi2vel</property>
           <property>velocities/p-aero-rad_sec</property>
           <table>
             <independentVar lookup="row">aero/alpha-deg</independentVar>
             <tableData>
               -8.0   0.057
                0.0  -0.044
               12.0  -0.175
               20.0  -0.119
             </tableData>
           </table>
       </product>
    </function>
    <function name="aero/moment/Yaw_rudder">
       <description>Cn_dr = -V_v a_v tau_r 1.055 = -0.0475 /rad (Nelson [8]; Aeromatic++ [10] -0.10)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>fcs/rudder-pos-rad</property>
           <value> -0.0475 </value>
       </product>
    </function>
    <function name="aero/moment/Yaw_aileron">
       <description>Adverse yaw Cn_da = -0.01 (Aeromatic++ [10] Light GA)</description>
       <product>
           <property>aero/qbar-psf</property>
           <property>metrics/Sw-sqft</property>
           <property>metrics/bw-ft</property>
           <property>fcs/left-aileron-pos-rad</property>
           <value> -0.01 </value>
       </product>
    </function>
    <function name="aero/moment/Yaw_propeller_gyro_correction">
       <description>Not aerodynamic: the yaw part of the gyroscopic correction (see PITCH): JSBSim's
          gyroscopic yaw moment is +64 omega q; this adds -(64 - 15.7) omega q</description>
       <product>
           <property>propulsion/engine[0]/propeller-rpm</property>
           <property>velocities/qi-rad_sec</property>
           <value> -5.058 </value>
       </product>
    </function>
  </axis>

 </aerodynamics>

</fdm_config>
