# stud_welding with the drive model on (rotor inertia and friction in the dynamics) and the electrical
# objective J = T + c_el E_el, swept over the station's electrical_weights (issue 12):
#   snakemake --cores 2 --configfile config/electrical/config.yaml
# Results go to results/stud_welding/electrical/, beside the default run's results/stud_welding/base/.
stations_dir: stations
stations:
  - stud_welding
scenarios:
  electrical:
    objective: electrical
    drives: {rotor_inertia: true, friction: true}
run_scenarios:
  - electrical
