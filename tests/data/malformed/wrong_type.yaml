# expect: 6 parameters.K_xyz.value | Input should be a valid number
skillspec: 1
name: wrong_type
abstract: true
parameters:
  K_xyz: {value: stiff, min: 100, max: 2000, unit: N/m}
