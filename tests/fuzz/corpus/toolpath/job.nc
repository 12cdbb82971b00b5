%
(appfab cam: job t)
(appfab-setup origin="model")
(appfab-setup stock_mm=[10,10,4])
G21 G90 G17 G94
G0 Z9.000
(operation finish)
S10000 M3
G0 X1.000 Y1.000 Z9.000
G1 X1.000 Y1.000 Z0.500 F600.0
G1 X5.250 Y1.000 Z0.500
G91 G1 X-1 Y0.5 Z0.1
G90 G20 G1 X0.1
G0 Z9.000
M5
M2
%
