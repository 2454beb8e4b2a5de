# expect: 7 parameters.K_r | duplicate key 'K_r' (first defined at line 6)
name: duplicate_key
abstract: true
parameters:
  K_xyz: {value: 500, min: 100, max: 2000}
  K_r: {value: 20, min: 5, max: 50}
  K_r: {value: 30, min: 5, max: 50}
