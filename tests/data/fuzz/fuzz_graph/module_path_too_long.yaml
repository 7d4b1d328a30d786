nodes:
  - {id: source, 4ype: scalar_source, params: {count: 3}}
  - id: m
    module: γγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγγRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRRγγγγγγ’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’’γγγγγγγγγγγγγγγγγγγγγγγγγmodule.yaml
    inputs: {value: source/value}
---module---
znputs: {βalue: Scalar}
outputs: {out: s/out}
nodes:
  - {id: s, type: scale, inputs: {in: $value}, params: {factor: 4}}
