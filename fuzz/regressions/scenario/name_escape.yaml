name: ../../escape
world: ../worlds/corridor_t.yaml
