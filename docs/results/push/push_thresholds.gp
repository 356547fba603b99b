$d0_0 << EOD
0 2.03310451
1 1.32148653
2 1.32148653
3 1.35540301
4 1.61848385
5 1.5
6 1.61848385
7 1.57798426
8 1
EOD
$d0_1 << EOD
0 1.98222979
1 1.39018996
2 1.28841875
3 1.53849809
4 2.25
5 1.70262802
6 1.53849809
7 1.53849809
8 2.03310451
EOD
$d0_2 << EOD
0 2.08528494
1 1.28841875
2 1.35540301
3 1.46246525
4 1.70262802
5 1.53849809
6 1.66002288
7 1.57798426
8 1.0256654
EOD
$d0_3 << EOD
0 2.08528494
1 1.32148653
2 1.35540301
3 1.53849809
4 1.74632665
5 1.53849809
6 1.61848385
7 1.57798426
8 1.07898923
EOD
$d1_0 << EOD
0 2.03310451
1 1.16421777
2 1.5
3 1.61848385
4 1.57798426
5 1.32148653
6 1.35540301
7 1.57798426
8 1.22474487
EOD
$d1_1 << EOD
0 1.98222979
1 1.93262813
2 1.70262802
3 1.53849809
4 1.53849809
5 1.28841875
6 1.46246525
7 2.25
8 1.28841875
EOD
$d1_2 << EOD
0 2.08528494
1 1.39018996
2 1.66002288
3 1.66002288
4 1.57798426
5 1.35540301
6 1.46246525
7 1.70262802
8 1.28841875
EOD
$d1_3 << EOD
0 2.08528494
1 1.32148653
2 0.926793307
3 1.61848385
4 1.57798426
5 1.35540301
6 1.53849809
7 1.79114681
8 1.28841875
EOD
$d2_0 << EOD
0 1.53849809
1 1.57798426
2 1.39018996
3 1.19409788
4 1.39018996
5 1.42586974
6 1.19409788
7 1.39018996
8 1.66002288
EOD
$d2_1 << EOD
0 1.57798426
1 1.74632665
2 1.61848385
3 1.66002288
4 1.93262813
5 1.61848385
6 1.66002288
7 1.93262813
8 1.74632665
EOD
$d2_2 << EOD
0 1.57798426
1 1.74632665
2 1.61848385
3 1.25617843
4 1.46246525
5 1.66002288
6 1.22474487
7 1.46246525
8 1.83711731
EOD
$d2_3 << EOD
0 1.57798426
1 1.74632665
2 1.57798426
3 1.25617843
4 1.46246525
5 1.57798426
6 1.22474487
7 1.42586974
8 1.83711731
EOD
$d3_0 << EOD
0 1.10668192
1 1
2 1.13508535
3 1.25617843
4 1.10668192
5 1.13508535
6 1.25617843
7 1.13508535
8 0.974976833
EOD
$d3_1 << EOD
0 1.13508535
1 1.05198951
2 1.10668192
3 1.28841875
4 1.13508535
5 1.10668192
6 1.28841875
7 1.13508535
8 1.0256654
EOD
$d3_2 << EOD
0 1.10668192
1 1
2 1.13508535
3 1.28841875
4 1.16421777
5 1.13508535
6 1.28841875
7 1.16421777
8 1.0256654
EOD
$d3_3 << EOD
0 1.10668192
1 1
2 1.13508535
3 1.28841875
4 1.16421777
5 1.13508535
6 1.28841875
7 1.16421777
8 1
EOD
set terminal pngcairo size 1200,900 font "sans,10"
set output "docs/results/push/push_thresholds.png"
set grid
set key top left
set multiplot layout 2,2 title "Largest push survived (0.1 s at the trunk, walking 0.1,0,0 m/s,m/s,rad/s; bisection to 5 %)"
set title "push +y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d0_0 using 1:2 with linespoints title "preview", $d0_1 using 1:2 with linespoints title "gyro", $d0_2 using 1:2 with linespoints title "fuzzy", $d0_3 using 1:2 with linespoints title "lqr"
set title "push -y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d1_0 using 1:2 with linespoints title "preview", $d1_1 using 1:2 with linespoints title "gyro", $d1_2 using 1:2 with linespoints title "fuzzy", $d1_3 using 1:2 with linespoints title "lqr"
set title "push +x"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d2_0 using 1:2 with linespoints title "preview", $d2_1 using 1:2 with linespoints title "gyro", $d2_2 using 1:2 with linespoints title "fuzzy", $d2_3 using 1:2 with linespoints title "lqr"
set title "push -x"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d3_0 using 1:2 with linespoints title "preview", $d3_1 using 1:2 with linespoints title "gyro", $d3_2 using 1:2 with linespoints title "fuzzy", $d3_3 using 1:2 with linespoints title "lqr"
unset multiplot
