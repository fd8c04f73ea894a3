<?xml version="1.0"?>
<!--
  Propeller of the pncag_fdm MQ-9A-class model (aircraft/mq9/mq9.xml): three blades, 8 ft, variable pitch.
  Written for this project; no published propeller data of the MQ-9 were found.

  Geometry: 3 blades (photographs of the MQ-9A); diameter 8 ft (96 in), the Aeromatic++ sample input
  utils/aeromatic++/samples/MQ9-Reaper.param of the JSBSim repository, which Raymer's statistical
  diameter of a three-blade propeller, 18 (hp)^0.25 in = 99 in at 900 hp (Aircraft Design, ch. 10),
  confirms. Speed: 2,000 propeller rpm (n = 33.33 rev/s), an assumption: no MQ-9 figure was found; a
  TPE331's reduction gearbox turns the propeller at a constant speed (it is a single-shaft engine), and
  2,000 rpm keeps the blades unstalled at full power up to the 15 km ceiling (at 1,591 rpm they stall at
  altitude below about 90 m/s). Tip Mach 0.75 static at sea level (Aeromatic++'s rule would take 0.88),
  0.89 helical at 125 m/s and 5.5 km. Gear ratio 20.9 (a 41,730 rpm engine speed; it only scales the
  engine rpm, which the engine tables do not use).
  Inertia: three aluminium blades of about 12 kg each as uniform rods, B m R^2 / 3 = 3 x 12 x 1.22^2 / 3
  = 17.9 kg m2 = 13.2 slug ft2; the TPE331's single-shaft rotor (compressor and turbines, about
  0.12 slug ft2, estimate) turns 20.9 times faster, so it adds 0.12 x 20.9^2 = 51 slug ft2 to the inertia
  the rpm dynamics see: 64 slug ft2. Its angular momentum, though, is only that of 0.12 x 20.9 = 2.5
  slug ft2 at propeller speed: the gyroscopic moment is that of 15.7 slug ft2. JSBSim uses one figure
  for both, so the model carries 64 here and aircraft/mq9/mq9.xml subtracts the excess gyroscopic
  moment (aerodynamics, "propeller gyro correction"). Both matter: with 15.7 here JSBSim's propulsion
  steady-state iteration (explicit 0.5 s steps) diverges from rpms far from the governed speed (a
  fresh FDM, or after a failed trim) and later trims fail; with 57 and no correction the fourfold
  gyroscopic pitch-yaw coupling spoiled the turn tracking at 70 m/s.
  Pitch: manual mode (no <maxrpm>, constspeed 0): the blade angle is set every frame by the propeller
  governor of aircraft/mq9/mq9.xml (channel "Propeller governor"), which holds about 2,000 rpm. JSBSim's
  own constant-speed governor (blade angle rate = rpm error x 1 deg/(rpm s), FGPropeller) diverges in
  JSBSim's propulsion steady-state iteration (0.5 s steps, FGPropulsion::GetSteadyState) for a propeller
  of this inertia: tried first, the trim failed with the propeller at 0 rpm. Blade-angle range 10-60 deg
  at 0.75 R; no feathering or reverse.
  Ct and Cp tables (rows: advance ratio J = V/(nD); columns: blade angle at 0.75 R, deg): blade-element
  momentum theory with Prandtl's tip loss, by scripts/mq9_propeller_tables.py (its docstring gives the
  blade chord, twist and section polar used). Peak efficiency J Ct/Cp per blade angle:
-->
<propeller version="1.1" name="mq9_propeller">
  <ixx unit="SLUG*FT2"> 64.0 </ixx>
  <diameter unit="IN"> 96.0 </diameter>
  <numblades> 3 </numblades>
  <gearratio> 20.87 </gearratio>
  <minpitch> 10 </minpitch>
  <maxpitch> 60 </maxpitch>
  <constspeed> 0 </constspeed>

  <table name="C_THRUST" type="internal">
    <!-- rows: advance ratio J; columns: blade angle at 0.75 R, deg -->
    <tableData>
                  10       15       20       25       30       35       40       45       50       55       60
       0.0    0.1067   0.1461   0.1751   0.1826   0.1607   0.1317   0.1143   0.1088   0.1038   0.0955   0.0843
       0.2    0.0824   0.1275   0.1656   0.1871   0.1803   0.1485   0.1240   0.1126   0.1088   0.1019   0.0917
       0.4    0.0423   0.0937   0.1457   0.1841   0.1964   0.1728   0.1388   0.1174   0.1103   0.1050   0.0960
       0.6   -0.0073   0.0472   0.1038   0.1607   0.2026   0.2036   0.1646   0.1295   0.1109   0.1056   0.0980
       0.8   -0.0648  -0.0060   0.0546   0.1156   0.1758   0.2209   0.2062   0.1587   0.1201   0.1051   0.0987
       1.0   -0.1292  -0.0651   0.0005   0.0662   0.1311   0.1943   0.2367   0.2014   0.1509   0.1099   0.0986
       1.2   -0.1999  -0.1296  -0.0582   0.0130   0.0832   0.1515   0.2175   0.2455   0.1935   0.1398   0.0993
       1.4   -0.2477  -0.1993  -0.1214  -0.0439   0.0323   0.1064   0.1777   0.2459   0.2413   0.1815   0.1231
       1.6   -0.2455  -0.2632  -0.1888  -0.1044  -0.0216   0.0588   0.1362   0.2100   0.2771   0.2272   0.1637
       1.8   -0.2631  -0.2668  -0.2606  -0.1685  -0.0784   0.0090   0.0929   0.1728   0.2483   0.2757   0.2073
       2.0   -0.2979  -0.2782  -0.2917  -0.2363  -0.1382  -0.0433   0.0477   0.1343   0.2159   0.2923   0.2532
       2.2   -0.3492  -0.3056  -0.2982  -0.3031  -0.2010  -0.0980   0.0007   0.0944   0.1825   0.2650   0.3004
       2.4   -0.4117  -0.3482  -0.3166  -0.3240  -0.2669  -0.1551  -0.0482   0.0531   0.1482   0.2370   0.3180
       2.6   -0.4777  -0.4049  -0.3480  -0.3351  -0.3327  -0.2148  -0.0992   0.0102   0.1128   0.2083   0.2961
       2.8   -0.5482  -0.4724  -0.3924  -0.3564  -0.3598  -0.2770  -0.1521  -0.0341   0.0763   0.1789   0.2735
       3.0   -0.6236  -0.5426  -0.4491  -0.3870  -0.3735  -0.3418  -0.2071  -0.0800   0.0386   0.1487   0.2502
       3.4   -0.7890  -0.6957  -0.5915  -0.4803  -0.4221  -0.4116  -0.3233  -0.1766  -0.0402   0.0858   0.2019
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <!-- rows: advance ratio J; columns: blade angle at 0.75 R, deg -->
    <tableData>
                  10       15       20       25       30       35       40       45       50       55       60
       0.0    0.0377   0.0609   0.0879   0.1132   0.1327   0.1652   0.2143   0.2588   0.2966   0.3296   0.3561
       0.2    0.0370   0.0629   0.0939   0.1246   0.1476   0.1671   0.2116   0.2655   0.3112   0.3524   0.3883
       0.4    0.0267   0.0572   0.0966   0.1355   0.1657   0.1800   0.2062   0.2597   0.3152   0.3642   0.4089
       0.6    0.0040   0.0375   0.0824   0.1372   0.1875   0.2110   0.2134   0.2491   0.3102   0.3672   0.4195
       0.8   -0.0350   0.0029   0.0533   0.1148   0.1860   0.2500   0.2576   0.2540   0.2986   0.3646   0.4242
       1.0   -0.0935  -0.0495   0.0080   0.0776   0.1578   0.2477   0.3201   0.3002   0.3011   0.3562   0.4253
       1.2   -0.1737  -0.1219  -0.0557   0.0236   0.1146   0.2161   0.3269   0.3893   0.3465   0.3575   0.4234
       1.4   -0.2469  -0.2160  -0.1394  -0.0488   0.0547   0.1696   0.2949   0.4291   0.4433   0.3984   0.4245
       1.6   -0.2543  -0.3194  -0.2445  -0.1407  -0.0230   0.1072   0.2488   0.4003   0.5548   0.4866   0.4588
       1.8   -0.2484  -0.3444  -0.3719  -0.2533  -0.1196   0.0279   0.1877   0.3585   0.5389   0.6251   0.5352
       2.0   -0.2329  -0.3509  -0.4479  -0.3873  -0.2358  -0.0693   0.1108   0.3030   0.5057   0.7180   0.6568
       2.2   -0.2099  -0.3512  -0.4700  -0.5352  -0.3724  -0.1848   0.0175   0.2331   0.4603   0.6982   0.8249
       2.4   -0.1998  -0.3465  -0.4852  -0.6031  -0.5299  -0.3194  -0.0927   0.1484   0.4023   0.6679   0.9386
       2.6   -0.2246  -0.3379  -0.4973  -0.6361  -0.7019  -0.4734  -0.2204   0.0484   0.3312   0.6268   0.9313
       2.8   -0.2570  -0.3370  -0.5078  -0.6666  -0.7948  -0.6473  -0.3660  -0.0673   0.2465   0.5745   0.9140
       3.0   -0.2929  -0.3714  -0.5172  -0.6941  -0.8461  -0.8414  -0.5297  -0.1991   0.1481   0.5107   0.8870
       3.4   -0.3726  -0.4701  -0.5547  -0.7513  -0.9426  -1.0960  -0.9127  -0.5117  -0.0911   0.3476   0.8040
    </tableData>
  </table>

</propeller>
