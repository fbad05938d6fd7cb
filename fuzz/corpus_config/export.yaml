export:
  location_id: ''
  frames_per_flank: 3
  bbox_source: doac
  species_override: ''
  species:
    zebra:
      genus: Equus
      specific_epithet: quagga
      animal_type: zebra_plains
    plains_zebra:
      genus: Equus
      specific_epithet: quagga
      animal_type: zebra_plains
    grevys_zebra:
      genus: Equus
      specific_epithet: grevyi
      animal_type: zebra_grevys
    giraffe:
      genus: Giraffa
      specific_epithet: reticulata
      animal_type: giraffe_reticulated
    reticulated_giraffe:
      genus: Giraffa
      specific_epithet: reticulata
      animal_type: giraffe_reticulated
    masai_giraffe:
      genus: Giraffa
      specific_epithet: tippelskirchi
      animal_type: giraffe_masai
    wild_dog:
      genus: Lycaon
      specific_epithet: pictus
      animal_type: wild_dog
    onager:
      genus: Equus
      specific_epithet: hemionus
      animal_type: onager
