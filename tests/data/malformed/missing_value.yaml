# expect: 5 parameters.K_xyz | missing required field 'value'
name: missing_value
abstract: true
parameters:
  K_xyz: {min: 100, max: 2000}
