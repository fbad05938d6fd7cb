species:
  zebra:
    body_length_m: 2.5
    body_height_m: 1.4
    surfaces:
    - left
    - right
    class_names:
    - zebra
    flanks:
    - left
    - right
  giraffe:
    body_length_m: 3.5
    body_height_m: 5.0
    surfaces:
    - left
    - right
    class_names:
    - giraffe
    flanks:
    - left
    - right
  tiger:
    body_length_m: 2.5
    body_height_m: 1.0
    surfaces:
    - left
    - right
    class_names:
    - tiger
    flanks:
    - left
    - right
  elephant:
    body_length_m: 6.0
    body_height_m: 3.0
    surfaces:
    - front
    - front-left
    - left
    - right
    - front-right
    class_names:
    - elephant
    flanks: []
  wild_dog:
    body_length_m: 1.1
    body_height_m: 0.7
    surfaces:
    - left
    - right
    class_names:
    - wild_dog
    - wild dog
    - painted
    flanks:
    - left
    - right
