$d0_0 << EOD
0 2.08528494
EOD
$d0_1 << EOD
0 2.08528494
EOD
$d0_2 << EOD
0 1.98222979
EOD
$d0_3 << EOD
0 1.98222979
EOD
$d1_0 << EOD
0 2.08528494
EOD
$d1_1 << EOD
0 2.08528494
EOD
$d1_2 << EOD
0 1.98222979
EOD
$d1_3 << EOD
0 1.98222979
EOD
$d2_0 << EOD
0 1.57798426
EOD
$d2_1 << EOD
0 1.53849809
EOD
$d2_2 << EOD
0 1.57798426
EOD
$d2_3 << EOD
0 1.66002288
EOD
$d3_0 << EOD
0 1.10668192
EOD
$d3_1 << EOD
0 1.10668192
EOD
$d3_2 << EOD
0 1.13508535
EOD
$d3_3 << EOD
0 1.13508535
EOD
set terminal pngcairo size 1200,900 font "sans,10"
set output "push_thresholds.png"
set grid
set key top left
set multiplot layout 2,2 title "Largest push survived (0.1 s at the trunk, walking 0.1,0,0 m/s,m/s,rad/s; bisection to 5 %)"
set title "push +y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0)
set xrange [-0.5:0.5]
set yrange [0:*]
plot $d0_0 using 1:2 with linespoints title "fuzzy", $d0_1 using 1:2 with linespoints title "fuzzy+step", $d0_2 using 1:2 with linespoints title "gyro", $d0_3 using 1:2 with linespoints title "gyro+step"
set title "push -y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0)
set xrange [-0.5:0.5]
set yrange [0:*]
plot $d1_0 using 1:2 with linespoints title "fuzzy", $d1_1 using 1:2 with linespoints title "fuzzy+step", $d1_2 using 1:2 with linespoints title "gyro", $d1_3 using 1:2 with linespoints title "gyro+step"
set title "push +x"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0)
set xrange [-0.5:0.5]
set yrange [0:*]
plot $d2_0 using 1:2 with linespoints title "fuzzy", $d2_1 using 1:2 with linespoints title "fuzzy+step", $d2_2 using 1:2 with linespoints title "gyro", $d2_3 using 1:2 with linespoints title "gyro+step"
set title "push -x"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0)
set xrange [-0.5:0.5]
set yrange [0:*]
plot $d3_0 using 1:2 with linespoints title "fuzzy", $d3_1 using 1:2 with linespoints title "fuzzy+step", $d3_2 using 1:2 with linespoints title "gyro", $d3_3 using 1:2 with linespoints title "gyro+step"
unset multiplot
