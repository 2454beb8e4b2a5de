# expect: 7 parameters.K_xyz.value | value 2500 is outside its box [100, 2000]
name: out_of_box
abstract: true
parameters:
  K_xyz:
    min: 100
    value: 2500
    max: 2000
