# The picture of docs/lammps-ovito.md: the frame dense.dump written by
#   spinshear export dense.sqlite --format lammps-dump --out dense.dump
# drawn as disks coloured by their spin in units of the shear rate (free rotation with the
# vorticity is omega = -gamma_dot/2). Run `gnuplot lammps-ovito-frame.gp` beside dense.dump.
gamma_dot = 5e-3
L = 40.0
tilt = 10.0
set terminal pngcairo size 560,480 font "sans,10" noenhanced
set output "lammps-ovito-frame.png"
set size ratio -1
set xrange [-1:L + tilt + 1]
set yrange [-1:L + 1]
set xlabel "x / a"
set ylabel "y / a"
set title "nu = 0.8, mu = 0.3, strain 3.25: the Lees-Edwards offset is the tilt of the cell"
set palette defined (-5.5 "blue", -0.5 "#d8d8d8", 4.5 "red")
set cbrange [-5.5:4.5]
set cblabel "omega / gamma_dot"
# The tilted cell: the dump's positions lie in it (0 <= x - tilt y / L < L).
set object 1 polygon from 0,0 to L,0 to L+tilt,L to tilt,L to 0,0 \
    fs empty border lc rgb "black" lw 1.5 front
# Dump columns: id type x y z vx vy vz omegaz radius.
plot "< awk 'NR > 9 {print $3, $4, $10, $9}' dense.dump" \
     using 1:2:3:($4 / gamma_dot) with circles lc palette fs solid 1.0 noborder notitle
