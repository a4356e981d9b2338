# expect: 4:14: YAML syntax error: mapping values are not allowed here
name: syntax
robot: robust
  environment: robust_site
