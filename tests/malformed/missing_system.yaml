# expect: missing field 'system'
name: x
group: SE2
task: p[0]
