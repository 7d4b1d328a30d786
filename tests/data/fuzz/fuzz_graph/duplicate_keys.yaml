nodes:
  - {id: source, type: scalar_source, params: {count: 3, count: 50}}
