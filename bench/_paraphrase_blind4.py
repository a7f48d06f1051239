"""The BLIND held-back paraphrase set of round 4 (issue 16): (scene, query, intended class) pairs and absent probes.

Written by hand, as users of a home/office robot would type them, by an engineer who saw neither the matcher
(mapper/vocab), its vocabulary program (scripts/make_vocab.py), nor the earlier sets (bench/_paraphrase_pairs.py,
bench/_paraphrase_fresh.py, bench/_paraphrase_blind.py), all burnt by tuning. Committed before anything was run
against it.

Scenes: the simulator's three small rooms (office, living, bedroom), its three cluttered rooms (kitchen, openoffice,
apartment; labels as `mapper.sim.make_scene` gives them) and "coco", where all 80 COCO classes are present. Every
pair's intended class is the one object class of that scene a neutral reader would pick (queries that could as well
name another class of the same scene were left out: "cupboard" in a kitchen with kitchen and wall cabinets, "chair"
in a room with chairs and office chairs); every probe names a thing that none of the scene's classes is (parts and
contents of a present object, "book" beside a bookshelf, were left out too).

Pair kinds: synonym, regional (British / American / Indian / Australian ... English), hypernym, hyponym, brand
(brand, model or genericised name), modifier (colour, material, size, place, other objects' names around the head
noun), description (a phrase saying what it is or does instead of its name), misspelling, variant (plural / case /
hyphen / spacing / spelling variant), loanword (Spanish, French, German, Italian, Portuguese, Dutch, Hindi in Latin
script, Japanese in romaji, as typed in mixed-language homes). Probe kinds: shares-word (contains a present class's
word), near (a near neighbour of a present class), other.

Halves: `half_of(scene, query)` is fixed by a hash, never by an outcome; both halves are held back ("blind4-A" and
"blind4-B"), the split only lets a later round tune on one of them if it must.
"""
from __future__ import annotations

# Round 3's kinds, row types and table parsing; the tables below are this round's own.
from ._paraphrase_blind import (PAIR_KINDS, PROBE_KINDS, BlindPair, BlindProbe, hashed_half, pairs_from,
                                probes_from)
from ._paraphrase_pairs import SCENE_LABELS as _EARLIER_LABELS  # office, living, bedroom, coco: same as before

#: each scene's classes; the cluttered rooms' in `make_scene` order (tests check both against the simulator)
SCENE_LABELS: dict[str, tuple[str, ...]] = {
    **{s: _EARLIER_LABELS[s] for s in ("office", "living", "bedroom")},
    "kitchen": ("refrigerator", "kitchen cabinet", "countertop", "stove", "towel", "microwave", "toaster oven",
        "toaster", "kettle", "mug", "sink", "bottle", "sponge", "dish rack", "wall cabinet", "kitchen island", "bowl",
        "apple", "cell phone", "book", "paper towel", "glass", "stool", "couch", "pillow", "rug", "coffee table",
        "remote control", "candle", "tv stand", "television set", "armchair", "side table", "lamp", "potted plant",
        "bookshelf", "curtain", "picture", "trash can", "clock"),
    "openoffice": ("desk", "computer monitor", "keyboard", "computer mouse", "office chair", "mug", "cell phone",
        "stapler", "desk lamp", "bottle", "filing cabinet", "bookshelf", "cabinet", "printer", "whiteboard",
        "water cooler", "couch", "rug", "coffee table", "magazine", "potted plant", "trash can", "conference table",
        "chair", "laptop", "notebook", "coat rack", "curtain", "clock", "backpack"),
    "apartment": ("bed", "pillow", "nightstand", "lamp", "alarm clock", "book", "eyeglasses", "wardrobe", "dresser",
        "television set", "remote control", "mirror", "rug", "laundry basket", "shoe", "towel rack", "towel",
        "curtain", "refrigerator", "kitchen cabinet", "countertop", "microwave", "toaster", "kettle", "mug",
        "cutting board", "wall cabinet", "table", "chair", "bowl", "apple", "bottle", "armchair", "side table",
        "potted plant", "bookshelf", "backpack"),
    "coco": _EARLIER_LABELS["coco"],
}


# kind | query | intended class
_PAIRS: dict[str, str] = {
    "office": """
synonym | bookcase | bookshelf
synonym | book shelves | bookshelf
synonym | dry-erase board | whiteboard
synonym | marker board | whiteboard
synonym | waste bin | trash bin
synonym | garbage bin | trash bin
synonym | computer screen | desktop monitor
synonym | houseplant | plant
synonym | desk chair | office chair
synonym | drinking bottle | water bottle
synonym | work desk | desk
synonym | storage cabinet | cabinet
synonym | computer monitor | desktop monitor
regional | rubbish bin | trash bin
regional | dustbin | trash bin
regional | wastebasket | trash bin
regional | school bag | backpack
regional | drink bottle | water bottle
regional | cupboard | cabinet
regional | almirah | cabinet
regional | pot plant | plant
regional | VDU | desktop monitor
hypernym | the bag | backpack
hypernym | some kind of light | lamp
hypernym | greenery | plant
hypernym | the seat by the desk | office chair
hyponym | swivel chair | office chair
hyponym | ergonomic chair | office chair
hyponym | standing desk | desk
hyponym | L-shaped desk | desk
hyponym | laser printer | printer
hyponym | inkjet printer | printer
hyponym | filing cabinet | cabinet
hyponym | pedal bin | trash bin
hyponym | recycling bin | trash bin
hyponym | desk lamp | lamp
hyponym | fiddle leaf fig | plant
hyponym | snake plant | plant
hyponym | meeting table | table
hyponym | ultrawide monitor | desktop monitor
hyponym | daypack | backpack
brand | iPad | tablet
brand | my galaxy tab | tablet
brand | Nalgene | water bottle
brand | hydro flask | water bottle
brand | Herman Miller Aeron | office chair
brand | IKEA Billy | bookshelf
brand | HP LaserJet | printer
brand | the Epson | printer
brand | Jansport | backpack
brand | Fjallraven Kanken | backpack
brand | Dell monitor | desktop monitor
brand | Anglepoise | lamp
modifier | the grey fabric office chair | office chair
modifier | tall wooden bookshelf | bookshelf
modifier | small green plant in the corner | plant
modifier | the black printer near the wall | printer
modifier | blue metal water bottle | water bottle
modifier | big white board on the wall | whiteboard
modifier | my black backpack with the zip | backpack
modifier | round meeting table | table
modifier | the lamp next to the desk | lamp
modifier | where is the trash bin under the desk | trash bin
modifier | the wide monitor on the desk | desktop monitor
modifier | grey steel cabinet | cabinet
description | thing I throw paper into | trash bin
description | the board you write on with markers | whiteboard
description | machine that puts documents on paper | printer
description | the screen the pc is plugged into | desktop monitor
description | where I keep my books | bookshelf
description | the bag with two shoulder straps | backpack
description | the green leafy thing in a pot | plant
description | the touchscreen slate I read on | tablet
misspelling | prnter | printer
misspelling | wite board | whiteboard
misspelling | backpak | backpack
misspelling | bookshlef | bookshelf
misspelling | cabnet | cabinet
misspelling | tablett | tablet
misspelling | moniter | desktop monitor
misspelling | offce chair | office chair
misspelling | trashbin | trash bin
variant | Printers | printer
variant | WHITE-BOARD | whiteboard
variant | water-bottle | water bottle
variant | Desktop Monitors | desktop monitor
variant | back pack | backpack
variant | the tables | table
loanword | mochila | backpack
loanword | Schreibtisch | desk
loanword | escritorio | desk
loanword | scrivania | desk
loanword | la poubelle | trash bin
loanword | papelera | trash bin
loanword | Mülleimer | trash bin
loanword | prullenbak | trash bin
loanword | kooda daan | trash bin
loanword | gomibako | trash bin
loanword | imprimante | printer
loanword | der Drucker | printer
loanword | stampante | printer
loanword | borraccia | water bottle
loanword | Trinkflasche | water bottle
loanword | suitou | water bottle
loanword | lampe | lamp
loanword | pianta | plant
loanword | Bücherregal | bookshelf
loanword | boekenkast | bookshelf
loanword | silla de oficina | office chair
loanword | Bürostuhl | office chair
loanword | tablette | tablet
loanword | armadio | cabinet
loanword | mesa | table
""",
    "living": """
synonym | couch | sofa
synonym | settee | sofa
synonym | throw pillow | cushion
synonym | scatter cushion | cushion
synonym | television | tv
synonym | tv unit | tv stand
synonym | media console | tv stand
synonym | entertainment center | tv stand
synonym | painting | picture
synonym | framed photo | picture
synonym | end table | side table
synonym | accent chair | armchair
synonym | bookcase | bookshelf
synonym | houseplant | plant
synonym | flower vase | vase
synonym | cocktail table | coffee table
regional | telly | tv
regional | chesterfield | sofa
regional | davenport | sofa
regional | easy chair | armchair
regional | pot plant | plant
regional | standard lamp | lamp
hypernym | a stringed instrument | guitar
hypernym | musical instrument | guitar
hypernym | artwork on the wall | picture
hypernym | a light | lamp
hyponym | acoustic guitar | guitar
hyponym | electric guitar | guitar
brand | fender stratocaster | guitar
hyponym | floor lamp | lamp
hyponym | three-seater | sofa
hyponym | loveseat | sofa
hyponym | recliner | armchair
hyponym | wingback chair | armchair
hyponym | oil painting | picture
hyponym | smart tv | tv
hyponym | flat screen tv | tv
hyponym | rubber plant | plant
hyponym | peace lily | plant
hyponym | ceramic vase | vase
hyponym | bolster cushion | cushion
brand | Samsung TV | tv
brand | LG OLED | tv
brand | Gibson Les Paul | guitar
brand | IKEA Lack coffee table | coffee table
brand | the Kallax shelf | bookshelf
brand | IKEA Poang | armchair
modifier | the big grey sofa | sofa
modifier | red velvet cushion | cushion
modifier | low wooden coffee table in the middle | coffee table
modifier | small round side table by the armchair | side table
modifier | black tv stand under the television | tv stand
modifier | the tall blue vase | vase
modifier | the leather armchair in the corner | armchair
modifier | picture above the sofa | picture
modifier | my old acoustic guitar leaning on the wall | guitar
modifier | white shelf full of books | bookshelf
modifier | the lamp with the beige shade | lamp
description | the thing the tv sits on | tv stand
description | the low table in front of the couch | coffee table
description | the single padded seat with arms | armchair
description | soft square thing on the sofa | cushion
description | where do I put flowers | vase
description | the instrument with six strings | guitar
description | framed thing hanging on the wall | picture
misspelling | sofaa | sofa
misspelling | cusion | cushion
misspelling | guiter | guitar
misspelling | armchiar | armchair
misspelling | cofee table | coffee table
misspelling | tv stnad | tv stand
misspelling | vaze | vase
misspelling | pictrue | picture
variant | TVs | tv
variant | T.V. | tv
variant | Cushions | cushion
variant | side-table | side table
variant | coffeetable | coffee table
variant | arm chair | armchair
variant | TV-stand | tv stand
variant | book shelf | bookshelf
loanword | el sofá | sofa
loanword | divano | sofa
loanword | Kissen | cushion
loanword | coussin | cushion
loanword | cuscino | cushion
loanword | guitarra | guitar
loanword | Gitarre | guitar
loanword | le canapé | sofa
loanword | fauteuil | armchair
loanword | poltrona | armchair
loanword | Sessel | armchair
loanword | terebi | tv
loanword | Fernseher | tv
loanword | televisor | tv
loanword | florero | vase
loanword | jarrón | vase
loanword | tableau | picture
loanword | quadro | picture
loanword | cuadro | picture
loanword | tasveer | picture
loanword | salontafel | coffee table
loanword | mesa de centro | coffee table
loanword | Couchtisch | coffee table
loanword | table basse | coffee table
loanword | pianta d'appartamento | plant
loanword | lampada | lamp
""",
    "bedroom": """
synonym | bedside table | nightstand
synonym | night table | nightstand
synonym | clothes closet | wardrobe
synonym | armoire | wardrobe
synonym | looking glass | mirror
synonym | laundry hamper | laundry basket
synonym | clothes hamper | laundry basket
synonym | gym bag | sports bag
synonym | notebook computer | laptop
synonym | pillows | pillow
synonym | writing desk | desk
synonym | reading light | lamp
synonym | houseplant | plant
synonym | drinking bottle | water bottle
regional | rucksack | backpack
regional | holdall | sports bag
regional | kit bag | sports bag
regional | linen basket | laundry basket
regional | dirty clothes basket | laundry basket
regional | almirah | wardrobe
regional | bedside locker | nightstand
regional | bedside cabinet | nightstand
regional | drink bottle | water bottle
regional | pot plant | plant
hypernym | my computer | laptop
hypernym | something to sleep on | bed
hypernym | a light | lamp
hyponym | double bed | bed
hyponym | king size bed | bed
hyponym | single bed | bed
hyponym | bunk bed | bed
hyponym | memory foam pillow | pillow
hyponym | duffel bag | sports bag
hyponym | duffle | sports bag
hyponym | full-length mirror | mirror
hyponym | bedside lamp | lamp
hyponym | gaming laptop | laptop
hyponym | ultrabook | laptop
hyponym | hiking backpack | backpack
hyponym | insulated flask | water bottle
hyponym | spider plant | plant
hyponym | walk-in wardrobe | wardrobe
hyponym | computer desk | desk
hyponym | wicker hamper | laundry basket
brand | MacBook | laptop
brand | my thinkpad | laptop
brand | Chromebook | laptop
brand | Nike duffel | sports bag
brand | Adidas gym bag | sports bag
brand | Eastpak | backpack
brand | Camelbak | water bottle
brand | Klean Kanteen | water bottle
brand | IKEA Malm bed | bed
brand | IKEA Pax | wardrobe
brand | Tempur pillow | pillow
modifier | the white fluffy pillow | pillow
modifier | small wooden nightstand left of the bed | nightstand
modifier | tall mirror on the wall | mirror
modifier | the big double bed | bed
modifier | my silver laptop on the desk | laptop
modifier | plastic laundry basket by the door | laundry basket
modifier | red sports bag on the floor | sports bag
modifier | grey school backpack | backpack
modifier | steel water bottle | water bottle
modifier | the chair at the desk | chair
modifier | the lamp on the nightstand | lamp
modifier | two-door white wardrobe | wardrobe
modifier | little potted plant by the window | plant
description | where I sleep | bed
description | the tall cupboard for hanging clothes | wardrobe
description | where I put dirty laundry | laundry basket
description | the glass I look at myself in | mirror
description | little table next to the bed | nightstand
description | the thing I rest my head on at night | pillow
description | the bag I take to the gym | sports bag
description | the portable computer | laptop
misspelling | nighstand | nightstand
misspelling | wardrobbe | wardrobe
misspelling | mirrer | mirror
misspelling | lapotp | laptop
misspelling | pilow | pillow
misspelling | laundary basket | laundry basket
misspelling | sprots bag | sports bag
misspelling | watter bottle | water bottle
variant | Night-Stand | nightstand
variant | night stand | nightstand
variant | Laptops | laptop
variant | BEDS | bed
variant | laundry-basket | laundry basket
variant | sport bag | sports bag
variant | Mirrors | mirror
loanword | la cama | bed
loanword | das Bett | bed
loanword | letto | bed
loanword | cama de casal | bed
loanword | almohada | pillow
loanword | oreiller | pillow
loanword | Kopfkissen | pillow
loanword | takiya | pillow
loanword | makura | pillow
loanword | mesita de noche | nightstand
loanword | table de chevet | nightstand
loanword | Nachttisch | nightstand
loanword | comodino | nightstand
loanword | nachtkastje | nightstand
loanword | Kleiderschrank | wardrobe
loanword | armario ropero | wardrobe
loanword | guarda-roupa | wardrobe
loanword | espejo | mirror
loanword | Spiegel | mirror
loanword | specchio | mirror
loanword | kagami | mirror
loanword | ordinateur portable | laptop
loanword | portátil | laptop
loanword | sac de sport | sports bag
loanword | Sporttasche | sports bag
loanword | wasmand | laundry basket
loanword | cesto de la ropa | laundry basket
loanword | sedia | chair
loanword | Stuhl | chair
""",
    "kitchen": """
synonym | fridge | refrigerator
synonym | ice box | refrigerator
synonym | cooker | stove
synonym | range | stove
synonym | cooktop | stove
synonym | microwave oven | microwave
synonym | electric kettle | kettle
synonym | coffee mug | mug
synonym | kitchen sink | sink
synonym | dish drainer | dish rack
synonym | drying rack for dishes | dish rack
synonym | paper towel roll | paper towel
synonym | garbage can | trash can
synonym | sofa | couch
synonym | tv | television set
synonym | remote | remote control
synonym | clicker | remote control
synonym | mobile phone | cell phone
synonym | smartphone | cell phone
synonym | throw pillow | pillow
synonym | area rug | rug
synonym | drapes | curtain
synonym | bar stool | stool
synonym | houseplant | potted plant
synonym | drinking glass | glass
synonym | wall clock | clock
synonym | bookcase | bookshelf
synonym | framed print | picture
regional | kitchen roll | paper towel
regional | the hob | stove
regional | rubbish bin | trash can
regional | dustbin | trash can
regional | washing-up sponge | sponge
regional | draining rack | dish rack
regional | tea towel | towel
regional | worktop | countertop
regional | the telly | television set
regional | mobile | cell phone
regional | settee | couch
regional | tumbler | glass
regional | upper cupboards | wall cabinet
hypernym | fruit | apple
hypernym | a seat without a back | stool
hypernym | something to read | book
hypernym | a timepiece | clock
hyponym | gas stove | stove
hyponym | induction hob | stove
hyponym | fridge freezer | refrigerator
hyponym | granny smith | apple
hyponym | a red delicious apple | apple
hyponym | scented candle | candle
hyponym | tealight | candle
hyponym | two-slice toaster | toaster
hyponym | whistling kettle | kettle
hyponym | pedal bin | trash can
hyponym | paperback | book
hyponym | cookbook | book
hyponym | cereal bowl | bowl
hyponym | water glass | glass
hyponym | wine bottle | bottle
hyponym | olive oil bottle | bottle
hyponym | blackout curtains | curtain
brand | iphone | cell phone
hyponym | scouring pad | sponge
hyponym | recliner | armchair
hyponym | floor lamp | lamp
brand | Smeg fridge | refrigerator
brand | Samsung Galaxy | cell phone
brand | Breville toaster oven | toaster oven
brand | Russell Hobbs kettle | kettle
brand | Scotch-Brite | sponge
brand | a roll of Bounty | paper towel
brand | Pyrex bowl | bowl
brand | Yankee Candle | candle
brand | a Coke bottle | bottle
brand | Sony Bravia | television set
brand | Dualit toaster | toaster
brand | Simplehuman bin | trash can
modifier | the big stainless steel fridge | refrigerator
modifier | white mug with a chipped handle | mug
modifier | the kettle on the counter | kettle
modifier | small toaster oven next to the microwave | toaster oven
modifier | lower kitchen cabinets under the counter | kitchen cabinet
modifier | cabinet under the sink | kitchen cabinet
modifier | the wall-mounted cupboard above the stove | wall cabinet
modifier | cabinet mounted high on the wall | wall cabinet
modifier | yellow sponge by the sink | sponge
modifier | clean dish towel hanging on the oven door | towel
modifier | the large glass bowl | bowl
modifier | tall wooden bar stool | stool
modifier | the island in the middle of the kitchen | kitchen island
modifier | the grey couch in the living area | couch
modifier | striped rug on the floor | rug
modifier | lit candle on the coffee table | candle
modifier | the round clock on the wall | clock
modifier | green apple in the bowl | apple
modifier | the tall lamp beside the armchair | lamp
modifier | the little side table by the armchair | side table
modifier | the empty glass on the counter | glass
description | the cold box for food | refrigerator
description | machine to heat food with waves | microwave
description | thing that boils water for tea | kettle
description | where I wash the dishes | sink
description | the rack where wet plates dry | dish rack
description | the freestanding counter in the centre of the kitchen | kitchen island
description | what I use to change channels | remote control
description | the fabric covering the window | curtain
description | the thing that tells the time | clock
description | the furniture the tv sits on | tv stand
description | a wax stick with a wick | candle
description | the little oven that toasts and bakes | toaster oven
misspelling | refridgerator | refrigerator
misspelling | microwvae | microwave
misspelling | kettel | kettle
misspelling | toastr | toaster
misspelling | spounge | sponge
variant | counter top | countertop
misspelling | dishrack | dish rack
misspelling | curtian | curtain
misspelling | candel | candle
misspelling | cel phone | cell phone
misspelling | tellevision | television set
misspelling | stoool | stool
variant | Mugs | mug
variant | APPLES | apple
variant | Paper-Towels | paper towel
variant | trash-can | trash can
variant | Kitchen Island | kitchen island
variant | toaster-oven | toaster oven
variant | remote-control | remote control
variant | Bowls | bowl
variant | Stools | stool
loanword | la nevera | refrigerator
loanword | Kühlschrank | refrigerator
loanword | frigo | refrigerator
loanword | geladeira | refrigerator
loanword | reizouko | refrigerator
loanword | koelkast | refrigerator
loanword | fornello | stove
loanword | der Herd | stove
loanword | la cuisinière | stove
loanword | chulha | stove
loanword | micro-ondes | microwave
loanword | Wasserkocher | kettle
loanword | bollitore | kettle
loanword | la bouilloire | kettle
loanword | waterkoker | kettle
loanword | taza | mug
loanword | Tasse | mug
loanword | lavello | sink
loanword | Spüle | sink
loanword | fregadero | sink
loanword | éponge | sponge
loanword | esponja | sponge
loanword | spugna | sponge
loanword | Schwamm | sponge
loanword | grille-pain | toaster
loanword | tostadora | toaster
loanword | cuenco | bowl
loanword | Schüssel | bowl
loanword | katori | bowl
loanword | manzana | apple
loanword | pomme | apple
loanword | Apfel | apple
loanword | ringo | apple
loanword | seb | apple
loanword | vela | candle
loanword | bougie | candle
loanword | Kerze | candle
loanword | candela | candle
loanword | tapis | rug
loanword | Teppich | rug
loanword | alfombra | rug
loanword | rideau | curtain
loanword | Vorhang | curtain
loanword | cortina | curtain
loanword | poubelle | trash can
loanword | Mülleimer | trash can
loanword | reloj | clock
loanword | horloge | clock
loanword | Uhr | clock
loanword | tokei | clock
loanword | taburete | stool
loanword | Hocker | stool
loanword | sgabello | stool
loanword | telecomando | remote control
loanword | Fernbedienung | remote control
loanword | mando a distancia | remote control
loanword | wo ist mein Handy | cell phone
loanword | celular | cell phone
loanword | libro | book
loanword | Buch | book
loanword | kitaab | book
loanword | vaso | glass
loanword | verre | glass
loanword | bicchiere | glass
loanword | botella | bottle
loanword | Flasche | bottle
loanword | bouteille | bottle
loanword | theedoek | towel
loanword | toalla | towel
loanword | Handtuch | towel
loanword | sofá | couch
loanword | poltrona | armchair
loanword | cuscino | pillow
loanword | lámpara | lamp
""",
    "openoffice": """
synonym | monitor | computer monitor
synonym | mouse | computer mouse
synonym | file cabinet | filing cabinet
synonym | boardroom table | conference table
synonym | meeting room table | conference table
synonym | water dispenser | water cooler
synonym | coat stand | coat rack
synonym | hat stand | coat rack
synonym | sofa | couch
synonym | dry erase board | whiteboard
synonym | coffee mug | mug
synonym | smartphone | cell phone
synonym | garbage can | trash can
synonym | houseplant | potted plant
synonym | bookcase | bookshelf
synonym | notepad | notebook
synonym | periodical | magazine
synonym | task chair | office chair
synonym | wall clock | clock
synonym | drapes | curtain
synonym | notebook computer | laptop
regional | rubbish bin | trash can
regional | wastepaper basket | trash can
regional | mobile phone | cell phone
regional | exercise book | notebook
regional | jotter | notebook
regional | drinks bottle | bottle
regional | rucksack | backpack
regional | hat tree | coat rack
regional | settee | couch
regional | cupboard | cabinet
hypernym | a reading lamp | desk lamp
hypernym | some office greenery | potted plant
hypernym | a bag | backpack
description | stationery tool for binding paper | stapler
hyponym | mechanical keyboard | keyboard
hyponym | wireless mouse | computer mouse
hyponym | trackball mouse | computer mouse
hyponym | 4K monitor | computer monitor
hyponym | curved monitor | computer monitor
hyponym | laser printer | printer
hyponym | four-drawer filing cabinet | filing cabinet
hyponym | swivel chair | office chair
hyponym | ergonomic mesh chair | office chair
hyponym | standing desk | desk
hyponym | ultrabook | laptop
hyponym | spiral notebook | notebook
brand | moleskine | notebook
hyponym | glossy magazine | magazine
hyponym | bottled water dispenser | water cooler
hyponym | laptop backpack | backpack
hyponym | monstera | potted plant
hyponym | gooseneck lamp | desk lamp
hyponym | android phone | cell phone
hyponym | stacking chair | chair
hyponym | plastic bottle | bottle
brand | MacBook Pro | laptop
brand | ThinkPad | laptop
brand | Logitech MX Master | computer mouse
brand | magic mouse | computer mouse
brand | Logitech keyboard | keyboard
brand | Dell UltraSharp | computer monitor
brand | Swingline | stapler
brand | Rapid stapler | stapler
brand | Brother printer | printer
brand | Xerox | printer
brand | Pixel phone | cell phone
brand | the Economist | magazine
brand | Time magazine | magazine
brand | Herman Miller chair | office chair
brand | Steelcase Leap | office chair
brand | Herschel bag | backpack
brand | Evian bottle | bottle
modifier | the black keyboard on the first desk | keyboard
modifier | red stapler | stapler
modifier | grey metal filing cabinet | filing cabinet
modifier | the long conference table in the meeting area | conference table
modifier | the whiteboard on the wall | whiteboard
modifier | the mesh office chair with wheels | office chair
modifier | small blue mug | mug
modifier | the wooden coat rack by the door | coat rack
modifier | green couch in the lounge corner | couch
modifier | low coffee table near the couch | coffee table
modifier | the tall bookshelf with binders | bookshelf
modifier | the lamp on my desk | desk lamp
modifier | the round clock above the door | clock
modifier | the backpack someone left under the desk | backpack
modifier | the open laptop on the conference table | laptop
modifier | the lined notebook next to the laptop | notebook
modifier | white printer in the corner | printer
modifier | the plain plastic chair by the conference table | chair
description | the machine that gives out cold water | water cooler
description | the thing I hang my coat on | coat rack
description | the gadget that staples paper together | stapler
description | the drawers where files are kept | filing cabinet
description | the thing I type on | keyboard
description | the big table where meetings happen | conference table
description | the board we draw diagrams on | whiteboard
description | the device that prints documents | printer
description | the paper pad I write notes in | notebook
description | the bin for waste paper | trash can
misspelling | keybord | keyboard
misspelling | stapeler | stapler
misspelling | moniter | computer monitor
misspelling | computor mouse | computer mouse
misspelling | filling cabinet | filing cabinet
misspelling | conferance table | conference table
variant | watercooler | water cooler
misspelling | magzine | magazine
misspelling | noteboook | notebook
misspelling | whitebaord | whiteboard
variant | coatrack | coat rack
misspelling | labtop | laptop
variant | Keyboards | keyboard
variant | Staplers | stapler
variant | FILING CABINETS | filing cabinet
variant | coat-rack | coat rack
variant | Desk Lamp | desk lamp
variant | water-cooler | water cooler
variant | conference-table | conference table
variant | Magazines | magazine
variant | Potted-Plants | potted plant
loanword | teclado | keyboard
loanword | Tastatur | keyboard
loanword | clavier | keyboard
loanword | tastiera | keyboard
loanword | toetsenbord | keyboard
loanword | ratón | computer mouse
loanword | souris | computer mouse
loanword | die Maus | computer mouse
loanword | grapadora | stapler
loanword | agrafeuse | stapler
loanword | Tacker | stapler
loanword | pinatrice | stapler
loanword | nietmachine | stapler
loanword | hochikisu | stapler
loanword | revista | magazine
loanword | Zeitschrift | magazine
loanword | rivista | magazine
loanword | cuaderno | notebook
loanword | cahier | notebook
loanword | Notizbuch | notebook
loanword | quaderno | notebook
loanword | nōto | notebook
loanword | perchero | coat rack
loanword | Garderobe | coat rack
loanword | portemanteau | coat rack
loanword | appendiabiti | coat rack
loanword | dispensador de agua | water cooler
loanword | Wasserspender | water cooler
loanword | fontaine à eau | water cooler
loanword | archivador | filing cabinet
loanword | Aktenschrank | filing cabinet
loanword | classeur à tiroirs | filing cabinet
loanword | mesa de reuniões | conference table
loanword | Konferenztisch | conference table
loanword | tavolo riunioni | conference table
loanword | pizarra blanca | whiteboard
loanword | lavagna bianca | whiteboard
loanword | tableau blanc | whiteboard
loanword | Schreibtischlampe | desk lamp
loanword | lampe de bureau | desk lamp
loanword | flexo | desk lamp
loanword | zaino | backpack
loanword | sac à dos | backpack
loanword | Drucker | printer
loanword | impressora | printer
""",
    "apartment": """
synonym | glasses | eyeglasses
synonym | spectacles | eyeglasses
synonym | chest of drawers | dresser
synonym | bedside table | nightstand
synonym | tv | television set
synonym | remote | remote control
synonym | tv remote | remote control
synonym | fridge | refrigerator
synonym | chopping board | cutting board
synonym | towel bar | towel rack
synonym | towel rail | towel rack
synonym | clothes hamper | laundry basket
synonym | area rug | rug
synonym | drapes | curtain
synonym | houseplant | potted plant
synonym | bookcase | bookshelf
synonym | dining table | table
synonym | coffee mug | mug
synonym | electric kettle | kettle
synonym | end table | side table
synonym | sneakers | shoe
synonym | microwave oven | microwave
synonym | closet | wardrobe
regional | specs | eyeglasses
regional | the telly | television set
regional | worktop | countertop
regional | trainers | shoe
regional | tallboy | dresser
regional | almirah | wardrobe
regional | linen basket | laundry basket
regional | rucksack | backpack
regional | upper cupboard | wall cabinet
regional | base unit | kitchen cabinet
regional | bedside cabinet | nightstand
hypernym | footwear | shoe
hypernym | fruit | apple
hypernym | some reading material | book
hypernym | a timepiece | alarm clock
hyponym | reading glasses | eyeglasses
hyponym | bifocals | eyeglasses
hyponym | running shoe | shoe
hyponym | loafer | shoe
hyponym | high heels | shoe
hyponym | queen bed | bed
hyponym | four-poster bed | bed
hyponym | heated towel rail | towel rack
hyponym | bath towel | towel
hyponym | hand towel | towel
hyponym | digital alarm clock | alarm clock
hyponym | paperback novel | book
hyponym | wooden chopping block | cutting board
hyponym | beer bottle | bottle
hyponym | soup bowl | bowl
hyponym | fuji apple | apple
hyponym | wingback chair | armchair
hyponym | dining chair | chair
hyponym | shag rug | rug
hyponym | sheer curtains | curtain
hyponym | pothos | potted plant
hyponym | mini fridge | refrigerator
brand | Ray-Ban | eyeglasses
brand | Nike Air Max | shoe
brand | Converse | shoe
brand | LG television | television set
brand | Roku remote | remote control
brand | Hamilton Beach toaster | toaster
brand | Smeg kettle | kettle
brand | IKEA Hemnes dresser | dresser
brand | IKEA Malm chest | dresser
brand | Samsonite backpack | backpack
brand | Whirlpool fridge | refrigerator
brand | a Heinz bottle | bottle
modifier | my black-rimmed glasses | eyeglasses
modifier | the white dresser with six drawers | dresser
modifier | the tall wardrobe by the bed | wardrobe
modifier | red alarm clock on the nightstand | alarm clock
modifier | my left running shoe | shoe
modifier | the blue towel on the rack | towel
modifier | the chrome towel rack in the bathroom | towel rack
modifier | the wooden cutting board on the counter | cutting board
modifier | small round dining table | table
modifier | the kitchen chair by the table | chair
modifier | the comfy armchair in the corner | armchair
modifier | little side table next to the armchair | side table
modifier | the nightstand on the left side of the bed | nightstand
modifier | white ceramic bowl | bowl
modifier | the long mirror on the wardrobe door | mirror
modifier | the bedside lamp | lamp
modifier | the flat screen on the wall | television set
modifier | my grey backpack by the door | backpack
modifier | the cabinets above the counter | wall cabinet
modifier | the cupboard below the countertop | kitchen cabinet
modifier | striped curtain on the bedroom window | curtain
modifier | the stainless steel toaster | toaster
description | the thing that wakes me up in the morning | alarm clock
description | the things I wear to see better | eyeglasses
description | low cabinet with drawers for folded clothes | dresser
description | where I hang my wet towel | towel rack
description | board for chopping vegetables | cutting board
description | the machine that browns bread | toaster
description | where I throw my dirty clothes | laundry basket
description | what I put on my feet | shoe
description | where the food stays cold | refrigerator
description | the surface where I prepare food | countertop
misspelling | eyeglases | eyeglasses
misspelling | drsser | dresser
misspelling | allarm clock | alarm clock
misspelling | cuting board | cutting board
misspelling | towl rack | towel rack
misspelling | wardobe | wardrobe
misspelling | micowave | microwave
misspelling | televison set | television set
misspelling | remot control | remote control
misspelling | bookshelve | bookshelf
misspelling | nighstand | nightstand
misspelling | refrigirator | refrigerator
variant | Shoes | shoe
variant | EYE GLASSES | eyeglasses
variant | alarm-clock | alarm clock
variant | towel-rack | towel rack
variant | Cutting Boards | cutting board
variant | TV set | television set
variant | wall-cabinet | wall cabinet
variant | Laundry Baskets | laundry basket
variant | Potted Plants | potted plant
loanword | gafas | eyeglasses
loanword | lunettes | eyeglasses
loanword | Brille | eyeglasses
loanword | occhiali | eyeglasses
loanword | óculos | eyeglasses
loanword | bril | eyeglasses
loanword | chashma | eyeglasses
loanword | megane | eyeglasses
loanword | zapato | shoe
loanword | chaussure | shoe
loanword | Schuh | shoe
loanword | scarpa | shoe
loanword | sapato | shoe
loanword | joota | shoe
loanword | kutsu | shoe
loanword | despertador | alarm clock
loanword | réveil | alarm clock
loanword | Wecker | alarm clock
loanword | sveglia | alarm clock
loanword | wekker | alarm clock
loanword | tabla de cortar | cutting board
loanword | planche à découper | cutting board
loanword | Schneidebrett | cutting board
loanword | tagliere | cutting board
loanword | manaita | cutting board
loanword | cómoda | dresser
loanword | Kommode | dresser
loanword | cassettiera | dresser
loanword | toallero | towel rack
loanword | porte-serviettes | towel rack
loanword | Handtuchhalter | towel rack
loanword | serviette de bain | towel
loanword | asciugamano | towel
loanword | tauliya | towel
loanword | armoire | wardrobe
loanword | Kleiderschrank | wardrobe
loanword | kledingkast | wardrobe
loanword | bollitore | kettle
loanword | yakan | kettle
loanword | tostapane | toaster
loanword | frigorífico | refrigerator
loanword | Kühlschrank | refrigerator
loanword | tapete | rug
loanword | sedia | chair
loanword | sillón | armchair
loanword | libro | book
loanword | Mochila | backpack
""",
    "coco": """
synonym | somebody | person
synonym | a human | person
synonym | bike | bicycle
synonym | automobile | car
synonym | motorbike | motorcycle
synonym | plane | airplane
synonym | omnibus | bus
synonym | railway train | train
synonym | traffic signal | traffic light
synonym | fireplug | fire hydrant
regional | pay and display machine | parking meter
synonym | park bench | bench
synonym | kitty | cat
synonym | doggo | dog
synonym | pony | horse
synonym | teddy | teddy bear
synonym | stuffed bear | teddy bear
synonym | knapsack | backpack
synonym | necktie | tie
synonym | luggage | suitcase
synonym | flying disc | frisbee
synonym | racquet | tennis racket
synonym | baseball mitt | baseball glove
synonym | doughnut | donut
synonym | frankfurter | hot dog
synonym | sofa | couch
synonym | houseplant | potted plant
synonym | television | tv
synonym | notebook computer | laptop
synonym | tv remote | remote
synonym | mobile phone | cell phone
synonym | fridge | refrigerator
synonym | microwave oven | microwave
synonym | blow dryer | hair drier
synonym | hairdryer | hair drier
synonym | kitchen table | dining table
synonym | washbasin | sink
synonym | coffee mug | cup
synonym | stemware | wine glass
regional | aeroplane | airplane
regional | lorry | truck
regional | brolly | umbrella
regional | purse | handbag
regional | the loo | toilet
regional | push bike | bicycle
regional | mobile | cell phone
regional | telly | tv
regional | rucksack | backpack
regional | stoplight | traffic light
regional | settee | couch
regional | kerb-side hydrant | fire hydrant
regional | the WC | toilet
description | some fruit, the yellow curved one | banana
description | a big wild animal with a trunk | elephant
description | a ruminant with wool | sheep
description | some livestock that gives milk | cow
hypernym | a timepiece | clock
description | cutlery for soup | spoon
hyponym | sparrow | bird
hyponym | pigeon | bird
hyponym | parrot | bird
hyponym | labrador | dog
hyponym | golden retriever | dog
hyponym | tabby cat | cat
hyponym | siamese | cat
hyponym | stallion | horse
hyponym | lamb | sheep
hyponym | holstein | cow
hyponym | grizzly | bear
hyponym | polar bear | bear
hyponym | african elephant | elephant
hyponym | sedan | car
hyponym | hatchback | car
hyponym | pickup truck | truck
hyponym | dump truck | truck
hyponym | double-decker bus | bus
hyponym | school bus | bus
hyponym | steam locomotive | train
hyponym | bullet train | train
hyponym | jetliner | airplane
hyponym | sailboat | boat
hyponym | canoe | boat
hyponym | mountain bike | bicycle
hyponym | soccer ball | sports ball
hyponym | basketball | sports ball
hyponym | volleyball | sports ball
hyponym | bow tie | tie
hyponym | carry-on | suitcase
hyponym | clutch bag | handbag
hyponym | golf umbrella | umbrella
hyponym | champagne flute | wine glass
hyponym | teacup | cup
hyponym | teaspoon | spoon
hyponym | steak knife | knife
hyponym | salad fork | fork
hyponym | salad bowl | bowl
hyponym | BLT | sandwich
hyponym | panini | sandwich
hyponym | navel orange | orange
hyponym | pepperoni pizza | pizza
hyponym | margherita | pizza
hyponym | glazed donut | donut
hyponym | cheesecake | cake
hyponym | birthday cake | cake
hyponym | electric toothbrush | toothbrush
hyponym | hardcover | book
hyponym | cuckoo clock | clock
hyponym | rocking chair | chair
hyponym | king-size bed | bed
hyponym | longboard skateboard | skateboard
hyponym | stunt kite | kite
hyponym | wooden bat | baseball bat
hyponym | smartphone | cell phone
hyponym | pop-up toaster | toaster
hyponym | wireless mouse | mouse
hyponym | mechanical keyboard | keyboard
hyponym | crystal vase | vase
brand | Harley-Davidson | motorcycle
brand | Boeing 747 | airplane
brand | a Toyota Corolla | car
brand | Tesla Model 3 | car
brand | Ford F-150 | truck
brand | Shinkansen | train
brand | iPhone | cell phone
brand | MacBook Air | laptop
brand | Samsonite | suitcase
brand | Louis Vuitton handbag | handbag
brand | Wilson tennis racket | tennis racket
brand | Louisville Slugger | baseball bat
brand | Rawlings glove | baseball glove
brand | Burton snowboard | snowboard
brand | Wham-O | frisbee
brand | Krispy Kreme | donut
brand | Oscar Mayer wiener | hot dog
brand | KitchenAid fridge | refrigerator
brand | Dyson Supersonic | hair drier
brand | Oral-B | toothbrush
brand | Fiskars | scissors
brand | Logitech mouse | mouse
brand | Steiff | teddy bear
brand | Chiquita | banana
brand | Moto Guzzi | motorcycle
modifier | the man in the red jacket | person
modifier | blue road bike leaning on the fence | bicycle
modifier | the white car parked outside | car
modifier | a red double decker | bus
modifier | yellow taxi | car
modifier | the little wooden boat at the dock | boat
modifier | the green traffic light at the corner | traffic light
modifier | the red stop sign | stop sign
modifier | wooden bench in the park | bench
modifier | the black and white cat on the sofa | cat
modifier | the brown dog in the garden | dog
modifier | a white horse in the field | horse
modifier | the tall giraffe | giraffe
modifier | striped zebra | zebra
modifier | my leather handbag | handbag
modifier | blue silk tie | tie
modifier | the big black suitcase | suitcase
modifier | the green glass bottle | bottle
modifier | red ceramic cup | cup
modifier | the silver fork on the plate | fork
modifier | sharp kitchen knife | knife
modifier | a ripe yellow banana | banana
modifier | red apple | apple
modifier | ham and cheese sandwich | sandwich
modifier | fresh broccoli | broccoli
modifier | orange carrot | carrot
modifier | chocolate cake | cake
modifier | the wooden dining table | dining table
modifier | the white porcelain toilet | toilet
modifier | the big flat tv | tv
modifier | the old laptop on the desk | laptop
modifier | the wireless keyboard | keyboard
modifier | the black tv remote on the couch | remote
modifier | the stainless microwave | microwave
modifier | the kitchen sink | sink
modifier | a thick paperback book | book
modifier | blue ceramic vase with flowers | vase
modifier | small pair of scissors | scissors
modifier | the fluffy brown teddy bear | teddy bear
modifier | pink toothbrush | toothbrush
modifier | a red kite in the sky | kite
modifier | the snowboard with stickers | snowboard
modifier | a pair of skis against the wall | skis
modifier | surfboard on the beach | surfboard
modifier | the leather baseball glove | baseball glove
modifier | the parking meter by the road | parking meter
modifier | the red fire hydrant | fire hydrant
description | the street pipe firefighters connect hoses to | fire hydrant
description | the machine where you pay for street parking | parking meter
description | the red octagonal sign | stop sign
description | the animal with a very long neck | giraffe
description | a striped horse-like animal | zebra
description | the plastic disc you throw in the park | frisbee
description | the board you ride on snow | snowboard
description | the long narrow boards for sliding down snow | skis
description | the board you ride waves on | surfboard
description | a flying toy on a string | kite
description | the board with four wheels | skateboard
description | the leather glove for catching baseballs | baseball glove
description | the wooden stick for hitting in baseball | baseball bat
description | the thing I cut paper with | scissors
description | the thing I brush my teeth with | toothbrush
description | the machine that dries your hair | hair drier
description | the appliance that toasts bread slices | toaster
description | the box that heats food in a minute | microwave
description | a sausage in a bun | hot dog
description | a green vegetable like a tiny tree | broccoli
description | the orange root vegetable | carrot
description | a round flat bread with tomato and cheese | pizza
description | the thing you sleep on | bed
description | the seat with four legs and a back | chair
misspelling | bycicle | bicycle
misspelling | motercycle | motorcycle
misspelling | airplan | airplane
misspelling | trafic light | traffic light
misspelling | fire hydrent | fire hydrant
regional | parking metre | parking meter
misspelling | giraff | giraffe
misspelling | elefant | elephant
misspelling | umbrela | umbrella
misspelling | suitcaes | suitcase
misspelling | frisbe | frisbee
misspelling | snowbaord | snowboard
misspelling | skatebord | skateboard
misspelling | surfbord | surfboard
misspelling | tenis racket | tennis racket
misspelling | wine glas | wine glass
misspelling | brocoli | broccoli
misspelling | sandwhich | sandwich
misspelling | bannana | banana
misspelling | carot | carrot
misspelling | piza | pizza
misspelling | micorwave | microwave
misspelling | refigerator | refrigerator
misspelling | sissors | scissors
misspelling | toothbursh | toothbrush
variant | hair dryer | hair drier
misspelling | keybaord | keyboard
variant | Bicycles | bicycle
variant | Traffic-Lights | traffic light
variant | STOP SIGN | stop sign
variant | Teddy-Bear | teddy bear
variant | hotdog | hot dog
variant | Wine Glasses | wine glass
variant | sportsball | sports ball
variant | baseball-bat | baseball bat
variant | Dining-Table | dining table
variant | cellphone | cell phone
variant | Potted Plants | potted plant
variant | tooth brush | toothbrush
variant | Giraffes | giraffe
variant | Knives | knife
variant | Buses | bus
variant | Sheep | sheep
variant | Donuts | donut
loanword | bicicleta | bicycle
loanword | Fahrrad | bicycle
loanword | vélo | bicycle
loanword | fiets | bicycle
loanword | jitensha | bicycle
loanword | coche | car
loanword | voiture | car
loanword | macchina | car
loanword | kuruma | car
loanword | avion | airplane
loanword | Flugzeug | airplane
loanword | hikouki | airplane
loanword | autobús | bus
loanword | Zug | train
loanword | treno | train
loanword | densha | train
loanword | Lastwagen | truck
loanword | barco | boat
loanword | semáforo | traffic light
loanword | Ampel | traffic light
loanword | feu rouge | traffic light
loanword | idrante | fire hydrant
loanword | banco del parque | bench
loanword | pájaro | bird
loanword | Vogel | bird
loanword | uccello | bird
loanword | oiseau | bird
loanword | chidiya | bird
loanword | tori | bird
loanword | gato | cat
loanword | Katze | cat
loanword | neko | cat
loanword | billi | cat
loanword | perro | dog
loanword | chien | dog
loanword | Hund | dog
loanword | hond | dog
loanword | kutta | dog
loanword | inu | dog
loanword | caballo | horse
loanword | cheval | horse
loanword | Pferd | horse
loanword | ghoda | horse
loanword | oveja | sheep
loanword | mouton | sheep
loanword | Schaf | sheep
loanword | vaca | cow
loanword | vache | cow
loanword | Kuh | cow
loanword | gaay | cow
loanword | elefante | elephant
loanword | haathi | elephant
loanword | zou | elephant
loanword | oso | bear
loanword | ours | bear
loanword | kuma | bear
loanword | cebra | zebra
loanword | jirafa | giraffe
loanword | kirin | giraffe
loanword | paraguas | umbrella
loanword | parapluie | umbrella
loanword | Regenschirm | umbrella
loanword | ombrello | umbrella
loanword | kasa | umbrella
loanword | chhatri | umbrella
loanword | bolso | handbag
loanword | sac à main | handbag
loanword | Handtasche | handbag
loanword | corbata | tie
loanword | cravate | tie
loanword | Krawatte | tie
loanword | cravatta | tie
loanword | maleta | suitcase
loanword | valise | suitcase
loanword | Koffer | suitcase
loanword | valigia | suitcase
loanword | mala de viagem | suitcase
loanword | cometa | kite
loanword | cerf-volant | kite
loanword | Drachen | kite
loanword | aquilone | kite
loanword | patang | kite
loanword | tako | kite
loanword | monopatín | skateboard
loanword | raquette de tennis | tennis racket
loanword | copa de vino | wine glass
loanword | verre à vin | wine glass
loanword | Weinglas | wine glass
loanword | calice | wine glass
loanword | tenedor | fork
loanword | fourchette | fork
loanword | Gabel | fork
loanword | forchetta | fork
loanword | cuchillo | knife
loanword | couteau | knife
loanword | Messer | knife
loanword | coltello | knife
loanword | chaaku | knife
loanword | cuchara | spoon
loanword | cuillère | spoon
loanword | Löffel | spoon
loanword | cucchiaio | spoon
loanword | chammach | spoon
loanword | plátano | banana
loanword | kela | banana
loanword | mela | apple
loanword | naranja | orange
loanword | arancia | orange
loanword | santra | orange
loanword | zanahoria | carrot
loanword | carotte | carrot
loanword | Karotte | carrot
loanword | gajar | carrot
loanword | ninjin | carrot
loanword | brócoli | broccoli
loanword | bocadillo | sandwich
loanword | gâteau | cake
loanword | Kuchen | cake
loanword | ciambella | donut
loanword | rosquilla | donut
loanword | silla | chair
loanword | chaise | chair
loanword | kursi | chair
loanword | isu | chair
loanword | cama | bed
loanword | Bett | bed
loanword | palang | bed
loanword | mesa de comedor | dining table
loanword | Esstisch | dining table
loanword | inodoro | toilet
loanword | toilettes | toilet
loanword | Klo | toilet
loanword | wc-pot | toilet
loanword | ordenador portátil | laptop
loanword | ratón del ordenador | mouse
loanword | mando | remote
loanword | télécommande | remote
loanword | móvil | cell phone
loanword | sumaho | cell phone
loanword | horno | oven
loanword | Backofen | oven
loanword | forno | oven
loanword | lavabo | sink
loanword | Waschbecken | sink
loanword | livre | book
loanword | reloj de pared | clock
loanword | jarrón | vase
loanword | tijeras | scissors
loanword | ciseaux | scissors
loanword | Schere | scissors
loanword | forbici | scissors
loanword | hasami | scissors
loanword | kainchi | scissors
loanword | osito de peluche | teddy bear
loanword | nounours | teddy bear
loanword | Teddybär | teddy bear
loanword | nuigurumi kuma | teddy bear
loanword | secador de pelo | hair drier
loanword | sèche-cheveux | hair drier
loanword | Föhn | hair drier
loanword | phon | hair drier
loanword | cepillo de dientes | toothbrush
loanword | brosse à dents | toothbrush
loanword | Zahnbürste | toothbrush
loanword | spazzolino | toothbrush
loanword | haburashi | toothbrush
loanword | persona | person
loanword | Mensch | person
loanword | aadmi | person
loanword | hito | person
loanword | moto | motorcycle
loanword | Motorrad | motorcycle
loanword | panchina | bench
loanword | ombrellone | umbrella
loanword | señal de stop | stop sign
loanword | parcmètre | parking meter
loanword | Parkuhr | parking meter
loanword | pelota | sports ball
loanword | palla | sports ball
loanword | bōru | sports ball
loanword | esquís | skis
loanword | tabla de surf | surfboard
loanword | planche de surf | surfboard
loanword | bate de béisbol | baseball bat
loanword | guante de béisbol | baseball glove
loanword | salchicha en pan | hot dog
loanword | Würstchen im Brötchen | hot dog
loanword | Brokkoli | broccoli
loanword | tazza | cup
loanword | ciotola | bowl
loanword | bol | bowl
loanword | televisión | tv
hypernym | a feline | cat
hypernym | canine | dog
hypernym | aircraft | airplane
hypernym | watercraft | boat
hypernym | rail vehicle | train
hypernym | neckwear | tie
hypernym | citrus fruit | orange
hypernym | root vegetable | carrot
hypernym | cruciferous vegetable | broccoli
hypernym | bovine | cow
hypernym | stuffed toy | teddy bear
hypernym | plush toy | teddy bear
hypernym | reading matter | book
""",
}

# kind | query
_PROBES: dict[str, str] = {
    "office": """
shares-word | whiteboard marker
shares-word | whiteboard eraser
shares-word | printer paper
shares-word | water cooler
shares-word | bottle opener
shares-word | desk fan
shares-word | desk phone
shares-word | chair mat
shares-word | office fridge
shares-word | trash bag
shares-word | bookshelf speaker
shares-word | monitor arm
shares-word | table fan
shares-word | table tennis paddle
shares-word | water heater
shares-word | chair cushion
near | sofa
near | couch
near | laptop
near | keyboard
near | computer mouse
near | stapler
near | projector
near | scanner
near | paper shredder
near | television
near | coat rack
near | briefcase
near | suitcase
near | handbag
near | coffee mug
near | stool
near | mirror
near | vase
near | filing tray
near | rug
near | wall clock
near | smartphone
other | fridge
other | microwave
other | coffee machine
other | bicycle
other | guitar
other | fire extinguisher
other | radiator
other | umbrella
other | pizza
other | toothbrush
other | bed
other | sink
other | cat
""",
    "living": """
shares-word | tv remote
shares-word | coffee maker
shares-word | coffee mug
shares-word | guitar amp
shares-word | bookshelf speaker
shares-word | tv antenna
shares-word | coffee grinder
shares-word | picture book
shares-word | standing fan
shares-word | table tennis table
shares-word | plant mister
near | piano
near | violin
near | ukulele
near | banjo
near | drum kit
near | rug
near | curtain
near | fireplace
near | footstool
near | bean bag
near | stool
near | dining table
near | mirror
near | wall clock
near | speaker
near | game console
near | blanket
near | candle
near | bowl
near | radiator
near | ceiling fan
other | bed
other | fridge
other | toaster
other | bicycle
other | dog
other | laptop
other | printer
other | toilet
other | bathtub
other | shoe
other | umbrella
other | backpack
""",
    "bedroom": """
shares-word | laundry detergent
shares-word | water glass
shares-word | laptop charger
shares-word | laptop stand
shares-word | desk fan
shares-word | bottle opener
shares-word | sports trophy
shares-word | fruit basket
shares-word | bed bug spray
shares-word | water pistol
shares-word | bag of chips
near | duvet
near | blanket
near | quilt
near | chest of drawers
near | sofa
near | suitcase
near | handbag
near | tablet
near | desktop pc
near | tv
near | alarm clock
near | rug
near | curtains
near | slippers
near | hair dryer
near | teddy bear
near | bookshelf
near | picture frame
near | vase
near | coat hanger
near | ironing board
other | fridge
other | microwave
other | bicycle
other | guitar
other | printer
other | toilet
other | sink
other | cat
other | car
other | piano
""",
    "kitchen": """
shares-word | dish soap
shares-word | oven glove
shares-word | trash bag
shares-word | apple juice
shares-word | phone charger
shares-word | coffee maker
shares-word | towel rack
shares-word | kitchen scale
shares-word | kitchen timer
shares-word | sponge cake
shares-word | bookend
shares-word | bottle opener
shares-word | candle snuffer
shares-word | rug beater
near | dishwasher
near | washing machine
near | blender
near | food processor
near | coffee machine
near | rice cooker
near | air fryer
near | frying pan
near | saucepan
near | wok
near | cutting board
near | knife block
near | spatula
near | ladle
near | plate
near | fork
near | spoon
near | teapot
near | jar
near | dining table
near | tablecloth
near | fireplace
other | banana
other | orange
other | bread
other | egg
other | bed
other | mirror
other | piano
other | laptop
other | printer
other | vase
other | radiator
other | bicycle
""",
    "openoffice": """
shares-word | desk phone
shares-word | whiteboard marker
shares-word | mouse pad
shares-word | monitor stand
shares-word | water heater
shares-word | trash compactor
shares-word | coat hanger
shares-word | bookshelf speaker
shares-word | printer toner
shares-word | magazine rack
shares-word | keyboard cover
near | projector
near | projector screen
near | paper shredder
near | fax machine
near | tablet
near | headphones
near | webcam
near | landline telephone
near | calculator
near | hole punch
near | tape dispenser
near | paper clip
near | sticky notes
near | newspaper
near | pc tower
near | tv
near | briefcase
near | suitcase
near | handbag
near | umbrella stand
near | letter tray
near | stool
near | bean bag
other | coffee machine
other | fridge
other | microwave
other | sink
other | vending machine
other | fire extinguisher
other | scissors
other | guitar
other | piano
other | bed
other | bicycle
other | dog
other | pizza
""",
    "apartment": """
shares-word | bookmark
shares-word | shoe rack
shares-word | shoe polish
shares-word | apple watch
shares-word | apple pie
shares-word | bottle opener
shares-word | laundry detergent
shares-word | table tennis paddle
shares-word | bed bug spray
shares-word | mirror ball
shares-word | kettlebell
near | contact lens case
near | wristwatch
near | sock
near | sofa
near | coffee table
near | bathtub
near | shower
near | toilet
near | sink
near | dishwasher
near | stove
near | blender
near | coffee maker
near | teapot
near | plate
near | frying pan
near | blanket
near | duvet
near | coat rack
near | ironing board
near | vacuum cleaner
near | hair dryer
near | toothbrush
near | candle
near | vase
other | banana
other | orange
other | bread
other | laptop
other | desk
other | printer
other | guitar
other | bicycle
other | cat
""",
    "coco": """
shares-word | baseball cap
shares-word | ski poles
shares-word | ski goggles
shares-word | tennis net
shares-word | bus stop
shares-word | book shelf
shares-word | toilet paper
shares-word | hairbrush
shares-word | wine cork
shares-word | knife sharpener
shares-word | apple pie
shares-word | orange juice
shares-word | pizza cutter
shares-word | hot tub
shares-word | sandwich board
shares-word | cake stand
shares-word | bicycle helmet
shares-word | motorcycle helmet
shares-word | boat anchor
shares-word | bench press
shares-word | umbrella stand
shares-word | skateboard ramp
shares-word | snowboard boots
shares-word | tie clip
shares-word | parking ticket
shares-word | cowbell
shares-word | zebra crossing
shares-word | mousetrap
shares-word | phone case
shares-word | oven mitt
shares-word | refrigerator magnet
shares-word | traffic cone
shares-word | hair clip
near | lion
near | tiger
near | wolf
near | fox
near | deer
near | goat
near | pig
near | donkey
near | camel
near | kangaroo
near | squirrel
near | rabbit
near | monkey
near | helicopter
near | hot air balloon
near | tractor
near | rocket
near | bread
near | lemon
near | cookie
near | pear
near | grapes
near | watermelon
near | dishwasher
near | blender
near | kettle
near | teapot
near | plate
near | chopsticks
near | frying pan
near | washing machine
near | bathtub
near | shower
near | pillow
near | blanket
near | wardrobe
near | lamp
near | mirror
near | curtain
near | rug
near | bookshelf
near | camera
near | headphones
near | printer
near | wristwatch
other | ladder
other | hammer
other | screwdriver
other | piano
other | guitar
other | violin
other | helmet
other | shoe
other | sock
other | jacket
other | eyeglasses
other | fire extinguisher
other | mailbox
other | fence
other | egg
other | cheese
other | tomato
other | potato
other | sushi
other | french fries
other | toothpaste
other | comb
other | candle
""",
}


def blind_pairs() -> list[BlindPair]:
    """Every (scene, query, intended class, kind), in file order."""
    return pairs_from(_PAIRS)


def blind_probes() -> list[BlindProbe]:
    """Every absent-object probe (scene, query, kind): no class of that scene is what the query names."""
    return probes_from(_PROBES)


def half_of(scene: str, query: str) -> str:
    """'blind4-A' or 'blind4-B', by the parity of sha1("round4|scene|query")'s first byte: fixed before any result
    (salted, so the halves are not those of round 3's hash)."""
    return hashed_half(scene, query, salt="round4", halves=("blind4-A", "blind4-B"))
