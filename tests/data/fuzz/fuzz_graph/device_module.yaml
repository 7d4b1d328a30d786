nodes:
  - {id: source, type: scalar_source}
  - {id: m, module: /dev/zero}
