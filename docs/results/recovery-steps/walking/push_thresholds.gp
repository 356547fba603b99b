$d0_0 << EOD
0 2.03310451
1 1.53849809
2 1.53849809
EOD
$d0_1 << EOD
0 1.0256654
1 1.46246525
2 1.66002288
EOD
$d0_2 << EOD
0 2.30774714
1 1.53849809
2 1.57798426
EOD
$d0_3 << EOD
0 1.35540301
1 1.42586974
2 1.25617843
EOD
$d1_0 << EOD
0 1.28841875
1 1.53849809
2 1.46246525
EOD
$d1_1 << EOD
0 1.28841875
1 1.66002288
2 1.46246525
EOD
$d1_2 << EOD
0 1.28841875
1 1.57798426
2 1.53849809
EOD
$d1_3 << EOD
0 1.25617843
1 1.05198951
2 1.42586974
EOD
set terminal pngcairo size 1200,500 font "sans,10"
set output "push_thresholds.png"
set grid
set key top left
set multiplot layout 1,2 title "Largest push survived (0.1 s at the trunk, walking 0.1,0,0 m/s,m/s,rad/s; bisection to 5 %)"
set title "push +y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("paper" 0, "ss_left_mid" 1, "ss_right_mid" 2)
set xrange [-0.5:2.5]
set yrange [0:*]
plot $d0_0 using 1:2 with linespoints title "gyro", $d0_1 using 1:2 with linespoints title "fuzzy", $d0_2 using 1:2 with linespoints title "gyro+step", $d0_3 using 1:2 with linespoints title "fuzzy+step"
set title "push -y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("paper" 0, "ss_left_mid" 1, "ss_right_mid" 2)
set xrange [-0.5:2.5]
set yrange [0:*]
plot $d1_0 using 1:2 with linespoints title "gyro", $d1_1 using 1:2 with linespoints title "fuzzy", $d1_2 using 1:2 with linespoints title "gyro+step", $d1_3 using 1:2 with linespoints title "fuzzy+step"
unset multiplot
