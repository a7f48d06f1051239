"""The BLIND held-back paraphrase set of round 5 (issue 16): (scene, query, intended class) pairs and absent probes.

Written by hand, as users of a home/office robot would type them, by an engineer who saw neither the matcher
(mapper/vocab), its vocabulary program (scripts/make_vocab.py), nor the tables of the earlier sets
(bench/_paraphrase_pairs.py, bench/_paraphrase_fresh.py, bench/_paraphrase_blind.py, bench/_paraphrase_blind4.py),
all burnt by tuning or by a run; only their row types, kinds and scene labels are imported. Committed before
anything was run against it.

Scenes: round 4's seven (SCENE_LABELS is imported from bench/_paraphrase_blind4.py and checked against the
simulator by the tests): the three small rooms (office, living, bedroom), the three cluttered rooms (kitchen,
openoffice, apartment) and "coco", where all 80 COCO classes are present. Every pair's intended class is the one
object class of that scene a neutral reader would pick; queries that could as well name another class of the same
scene were left out ("bag" in a bedroom with a backpack and a sports bag, "oven" in a kitchen with a stove and a
toaster oven, "cupboard" in an open office with a cabinet and a filing cabinet). Every probe names a thing that
none of the scene's classes is; parts and contents of present objects were left out.

The queries try to be new: second and third ways of saying a class rather than its first synonym, longer
phrasings, descriptions of what a thing does or where it stands, brands, and typos as people make them. Loan words
are about a fifth of the pairs (round 4 had a third).

Pair kinds: synonym, regional (British / American / Indian / Australian / Canadian ... English), hypernym,
hyponym, brand (brand, model or genericised name), modifier (colour, material, size, place, other objects' names
around the head noun), description (a phrase saying what it is or does instead of its name), misspelling, variant
(plural / case / hyphen / spacing / spelling variant), loanword (Spanish, French, German, Italian, Portuguese, Hindi
in Latin script, Japanese in romaji). Probe kinds: shares-word (contains a present class's word), near (a near
neighbour of a present class), other.

Halves: `half_of(scene, query)` is fixed by a salted hash, never by an outcome; both halves are held back
("blind5-A" and "blind5-B"), the split only lets a later round tune on one of them if it must.
"""
from __future__ import annotations

# Round 3's kinds, row types and table parsing, round 4's scenes; the tables below are this round's own.
from ._paraphrase_blind import (PAIR_KINDS, PROBE_KINDS, BlindPair, BlindProbe, hashed_half, pairs_from,
                                probes_from)
from ._paraphrase_blind4 import SCENE_LABELS

__all__ = ["PAIR_KINDS", "PROBE_KINDS", "SCENE_LABELS", "BlindPair", "BlindProbe", "blind_pairs", "blind_probes",
           "half_of"]

# kind | query | intended class
_PAIRS: dict[str, str] = {
    "office": """
description | the piece of furniture with drawers I type at  | desk
hyponym     | sit-stand desk                                 | desk
modifier    | the standing desk by the window                | desk
hyponym     | writing bureau                                 | desk
misspelling | dsek                                           | desk
variant     | DESKS                                          | desk
loanword    | Schreibtisch                                   | desk
synonym     | computer screen                                | desktop monitor
synonym     | PC display                                     | desktop monitor
brand       | the Dell UltraSharp                            | desktop monitor
modifier    | the 27-inch 4K display                         | desktop monitor
hyponym     | widescreen LCD                                 | desktop monitor
misspelling | moniter                                        | desktop monitor
variant     | desk-top monitor                               | desktop monitor
description | the big screen plugged into the computer       | desktop monitor
loanword    | pantalla del ordenador                         | desktop monitor
synonym     | swivel chair                                   | office chair
synonym     | task chair                                     | office chair
brand       | Herman Miller Aeron                            | office chair
hypernym    | seat                                           | office chair
modifier    | the black mesh chair on castors                | office chair
description | what I sit on while I work                     | office chair
hyponym     | gaming chair                                   | office chair
regional    | revolving chair                                | office chair
misspelling | ofice chiar                                    | office chair
variant     | Office-Chair                                   | office chair
loanword    | Bürostuhl                                      | office chair
synonym     | dry-erase board                                | whiteboard
synonym     | marker board                                   | whiteboard
hypernym    | board                                          | whiteboard
description | the board you write on with markers            | whiteboard
modifier    | the glossy white board on the wall             | whiteboard
misspelling | whitebaord                                     | whiteboard
variant     | white-board                                    | whiteboard
loanword    | tableau blanc                                  | whiteboard
hypernym    | shelves                                        | bookshelf
brand       | the IKEA Billy                                 | bookshelf
modifier    | the tall wooden shelf full of binders          | bookshelf
description | where the books are kept                       | bookshelf
misspelling | bookshlef                                      | bookshelf
variant     | book shelves                                   | bookshelf
loanword    | hondana                                        | bookshelf
hyponym     | laptop backpack                                | backpack
brand       | my grey Osprey pack                            | backpack
regional    | haversack                                      | backpack
description | the bag with two shoulder straps               | backpack
misspelling | backpak                                        | backpack
loanword    | zaino                                          | backpack
synonym     | drinking bottle                                | water bottle
regional    | drink bottle                                   | water bottle
brand       | my Hydro Flask                                 | water bottle
brand       | the Nalgene                                    | water bottle
modifier    | the steel flask next to the keyboard           | water bottle
hyponym     | sports bottle                                  | water bottle
description | what I drink water from at my desk             | water bottle
misspelling | watter botle                                   | water bottle
variant     | waterbottle                                    | water bottle
loanword    | paani ki botal                                 | water bottle
brand       | iPad Air                                       | tablet
brand       | Galaxy Tab                                     | tablet
description | the flat touchscreen computer without a keyboard | tablet
misspelling | tabelt                                         | tablet
variant     | Tablets                                        | tablet
loanword    | tableta                                        | tablet
hyponym     | peace lily                                     | plant
hyponym     | cactus                                         | plant
hyponym     | ficus                                          | plant
description | the leafy green thing in the corner            | plant
regional    | pot plant                                      | plant
hypernym    | greenery                                       | plant
misspelling | plnat                                          | plant
loanword    | pianta                                         | plant
hyponym     | desk lamp                                      | lamp
synonym     | reading light                                  | lamp
brand       | the Anglepoise                                 | lamp
modifier    | the gooseneck light on the desk                | lamp
description | the thing I switch on when it gets dark        | lamp
misspelling | lmap                                           | lamp
variant     | LAMPS                                          | lamp
loanword    | Leuchte                                        | lamp
hyponym     | meeting table                                  | table
hyponym     | folding table                                  | table
modifier    | the round table in the middle of the room      | table
misspelling | tabble                                         | table
loanword    | mez                                            | table
synonym     | wastebasket                                    | trash bin
regional    | rubbish bin                                    | trash bin
regional    | wastepaper basket                              | trash bin
regional    | garbage can                                    | trash bin
description | where I throw used paper                       | trash bin
misspelling | trahs bin                                      | trash bin
variant     | trash-bin                                      | trash bin
loanword    | gomibako                                       | trash bin
loanword    | poubelle                                       | trash bin
synonym     | cupboard                                       | cabinet
hyponym     | filing cabinet                                 | cabinet
modifier    | the grey steel cupboard                        | cabinet
misspelling | cabnet                                         | cabinet
variant     | Cabinets                                       | cabinet
loanword    | almari                                         | cabinet
brand       | the HP LaserJet                                | printer
brand       | Canon Pixma                                    | printer
hyponym     | laser printer                                  | printer
hyponym     | inkjet                                         | printer
regional    | printing machine                               | printer
description | the machine that puts my documents on paper    | printer
misspelling | priner                                         | printer
loanword    | Drucker                                        | printer
hypernym    | bag                                            | backpack
hypernym    | light fixture                                  | lamp
""",
    "living": """
regional    | settee                                         | sofa
regional    | davenport                                      | sofa
regional    | chesterfield                                   | sofa
regional    | lounge suite                                   | sofa
hyponym     | loveseat                                       | sofa
hyponym     | L-shaped sectional                             | sofa
hyponym     | sofa bed                                       | sofa
brand       | the IKEA Klippan                               | sofa
description | the long padded seat for three people          | sofa
misspelling | soafa                                          | sofa
loanword    | divano                                         | sofa
synonym     | throw pillow                                   | cushion
regional    | scatter cushion                                | cushion
modifier    | the little square pillow on the couch          | cushion
hyponym     | bolster                                        | cushion
misspelling | kushion                                        | cushion
variant     | Cushions                                       | cushion
loanword    | coussin                                        | cushion
regional    | cocktail table                                 | coffee table
regional    | centre table                                   | coffee table
description | the low table in front of the settee           | coffee table
misspelling | cofee table                                    | coffee table
variant     | coffee-table                                   | coffee table
loanword    | table basse                                    | coffee table
loanword    | Couchtisch                                     | coffee table
regional    | TV unit                                        | tv stand
regional    | entertainment center                           | tv stand
synonym     | media console                                  | tv stand
synonym     | lowboard                                       | tv stand
description | the low cabinet the telly sits on              | tv stand
misspelling | TV stnad                                       | tv stand
variant     | tv-stand                                       | tv stand
loanword    | meuble TV                                      | tv stand
regional    | telly                                          | tv
synonym     | flatscreen                                     | tv
hyponym     | smart TV                                       | tv
brand       | the Sony Bravia                                | tv
brand       | the Samsung QLED                               | tv
regional    | idiot box                                      | tv
description | the thing we watch Netflix on                  | tv
misspelling | telvision                                      | tv
variant     | T.V.                                           | tv
loanword    | Fernseher                                      | tv
hyponym     | acoustic guitar                                | guitar
hyponym     | bass guitar                                    | guitar
brand       | the Fender Stratocaster                        | guitar
synonym     | six-string                                     | guitar
description | the instrument with strings leaning on the wall | guitar
misspelling | guiter                                         | guitar
loanword    | violão                                         | guitar
loanword    | chitarra                                       | guitar
hyponym     | floor lamp                                     | lamp
regional    | standard lamp                                  | lamp
regional    | torchiere                                      | lamp
modifier    | the reading light by the armchair              | lamp
misspelling | lammp                                          | lamp
loanword    | Stehlampe                                      | lamp
hyponym     | fiddle-leaf fig                                | plant
hyponym     | monstera                                       | plant
hyponym     | pothos                                         | plant
synonym     | indoor plant                                   | plant
modifier    | the potted palm near the window                | plant
misspelling | plantt                                         | plant
loanword    | Pflanze                                        | plant
variant     | book case                                      | bookshelf
brand       | IKEA Kallax                                    | bookshelf
modifier    | the shelves with the novels                    | bookshelf
description | the tall unit full of books                    | bookshelf
misspelling | bookself                                       | bookshelf
loanword    | estantería                                     | bookshelf
synonym     | easy chair                                     | armchair
hyponym     | wingback chair                                 | armchair
hyponym     | club chair                                     | armchair
hyponym     | recliner                                       | armchair
brand       | the La-Z-Boy                                   | armchair
description | the comfy seat for one person                  | armchair
variant     | arm chair                                      | armchair
misspelling | armchiar                                       | armchair
loanword    | fauteuil                                       | armchair
loanword    | Sessel                                         | armchair
regional    | end table                                      | side table
regional    | occasional table                               | side table
regional    | lamp table                                     | side table
description | the little table beside the armchair           | side table
variant     | sidetable                                      | side table
misspelling | side tabel                                     | side table
loanword    | Beistelltisch                                  | side table
hyponym     | flower vase                                    | vase
modifier    | the Ming vase on the mantelpiece               | vase
description | the ceramic vessel we put cut flowers in       | vase
misspelling | vaze                                           | vase
variant     | vases                                          | vase
loanword    | jarrón                                         | vase
loanword    | kabin                                          | vase
synonym     | painting                                       | picture
synonym     | artwork                                        | picture
hyponym     | framed photo                                   | picture
hyponym     | canvas print                                   | picture
modifier    | the picture frame above the sofa               | picture
hyponym     | family portrait                                | picture
misspelling | picutre                                        | picture
variant     | pic                                            | picture
loanword    | tasveer                                        | picture
loanword    | quadro                                         | picture
hypernym    | musical instrument                             | guitar
hypernym    | stringed instrument                            | guitar
hypernym    | wall decor                                     | picture
""",
    "bedroom": """
hyponym     | double bed                                     | bed
hyponym     | king-size bed                                  | bed
hyponym     | bunk bed                                       | bed
regional    | divan                                          | bed
hyponym     | four-poster                                    | bed
description | where I sleep at night                         | bed
misspelling | bedd                                           | bed
variant     | Beds                                           | bed
loanword    | palang                                         | bed
loanword    | futon                                          | bed
hyponym     | memory-foam pillow                             | pillow
synonym     | head pillow                                    | pillow
description | the soft thing I rest my head on               | pillow
misspelling | pilow                                          | pillow
variant     | pillows                                        | pillow
loanword    | oreiller                                       | pillow
loanword    | makura                                         | pillow
regional    | bedside table                                  | nightstand
synonym     | night table                                    | nightstand
regional    | bedside cabinet                                | nightstand
description | the little table next to the bed               | nightstand
misspelling | nite stand                                     | nightstand
variant     | night-stand                                    | nightstand
loanword    | table de chevet                                | nightstand
loanword    | criado-mudo                                    | nightstand
hyponym     | bedside lamp                                   | lamp
synonym     | reading lamp                                   | lamp
description | the little light by the bed                    | lamp
brand       | the IKEA lamp with the paper shade             | lamp
misspelling | lanp                                           | lamp
loanword    | lámpara                                        | lamp
regional    | closet                                         | wardrobe
synonym     | armoire                                        | wardrobe
regional    | almirah                                        | wardrobe
regional    | clothes cupboard                               | wardrobe
description | the tall cupboard where my clothes hang        | wardrobe
misspelling | wardrob                                        | wardrobe
variant     | ward-robe                                      | wardrobe
loanword    | Kleiderschrank                                 | wardrobe
loanword    | guarda-roupa                                   | wardrobe
synonym     | study desk                                     | desk
regional    | study table                                    | desk
synonym     | writing table                                  | desk
modifier    | the white desk under the window                | desk
misspelling | deks                                           | desk
loanword    | tsukue                                         | desk
loanword    | scrivania                                      | desk
modifier    | the wooden chair at the desk                   | chair
hypernym    | seat                                           | chair
hyponym     | dining chair                                   | chair
misspelling | chiar                                          | chair
variant     | Chairs                                         | chair
loanword    | kursi                                          | chair
loanword    | Stuhl                                          | chair
brand       | Fjällräven Kånken                              | backpack
hyponym     | school backpack                                | backpack
description | the bag with two straps I take to school       | backpack
misspelling | rucksak                                        | backpack
variant     | back pack                                      | backpack
loanword    | randoseru                                      | backpack
loanword    | mochila                                        | backpack
synonym     | gym bag                                        | sports bag
synonym     | duffel bag                                     | sports bag
regional    | holdall                                        | sports bag
regional    | kit bag                                        | sports bag
brand       | the Adidas duffel                              | sports bag
description | the bag with my football kit in it             | sports bag
misspelling | sprots bag                                     | sports bag
variant     | sport bag                                      | sports bag
loanword    | Sporttasche                                    | sports bag
loanword    | sac de sport                                   | sports bag
hyponym     | insulated bottle                               | water bottle
brand       | the CamelBak                                   | water bottle
modifier    | the bottle on the nightstand                   | water bottle
description | the thing I keep my drinking water in          | water bottle
misspelling | water botlle                                   | water bottle
loanword    | suitou                                         | water bottle
synonym     | notebook computer                              | laptop
brand       | MacBook Pro                                    | laptop
brand       | Chromebook                                     | laptop
description | the portable computer that folds shut          | laptop
variant     | lap top                                        | laptop
misspelling | labtop                                         | laptop
loanword    | ordinateur portable                            | laptop
hyponym     | succulent                                      | plant
hyponym     | aloe vera                                      | plant
hyponym     | potted fern                                    | plant
modifier    | the little green plant on the windowsill       | plant
misspelling | palnt                                          | plant
loanword    | paudha                                         | plant
synonym     | looking glass                                  | mirror
hyponym     | full-length mirror                             | mirror
hyponym     | vanity mirror                                  | mirror
description | the glass I check my outfit in                 | mirror
misspelling | mirorr                                         | mirror
variant     | Mirrors                                        | mirror
loanword    | espejo                                         | mirror
loanword    | aaina                                          | mirror
regional    | hamper                                         | laundry basket
synonym     | clothes hamper                                 | laundry basket
regional    | washing basket                                 | laundry basket
description | the basket for dirty clothes                   | laundry basket
misspelling | landry basket                                  | laundry basket
variant     | laundry-basket                                 | laundry basket
loanword    | Wäschekorb                                     | laundry basket
loanword    | cesto della biancheria                         | laundry basket
hypernym    | computer                                       | laptop
hypernym    | lighting                                       | lamp
""",
    "kitchen": """
regional    | fridge-freezer                                 | refrigerator
regional    | icebox                                         | refrigerator
brand       | the Smeg                                       | refrigerator
hyponym     | American-style fridge                          | refrigerator
description | the tall cold box that keeps the milk          | refrigerator
misspelling | refridgerator                                  | refrigerator
loanword    | reizouko                                       | refrigerator
loanword    | geladeira                                      | refrigerator
loanword    | Kühlschrank                                    | refrigerator
regional    | base unit                                      | kitchen cabinet
synonym     | lower cupboard                                 | kitchen cabinet
modifier    | the cupboard under the sink                    | kitchen cabinet
description | the floor cupboards below the worktop          | kitchen cabinet
variant     | kitchen cabinets                               | kitchen cabinet
misspelling | kitchen cabniet                                | kitchen cabinet
regional    | worktop                                        | countertop
regional    | benchtop                                       | countertop
synonym     | kitchen counter                                | countertop
modifier    | the granite counter by the wall                | countertop
misspelling | counter top                                    | countertop
loanword    | plan de travail                                | countertop
loanword    | Arbeitsplatte                                  | countertop
regional    | cooker                                         | stove
regional    | hob                                            | stove
regional    | range                                          | stove
hyponym     | gas burners                                    | stove
hyponym     | induction cooktop                              | stove
misspelling | stvoe                                          | stove
loanword    | cuisinière                                     | stove
loanword    | fogão                                          | stove
loanword    | chulha                                         | stove
synonym     | hand towel                                     | towel
regional    | tea towel                                      | towel
regional    | dish towel                                     | towel
modifier    | the striped cloth towel on the oven door       | towel
loanword    | tauliya                                        | towel
synonym     | microwave oven                                 | microwave
regional    | the nuker                                      | microwave
description | the box that heats food in two minutes         | microwave
misspelling | microwve                                       | microwave
variant     | micro-wave                                     | microwave
loanword    | Mikrowelle                                     | microwave
loanword    | denshi renji                                   | microwave
synonym     | countertop oven                                | toaster oven
synonym     | mini oven                                      | toaster oven
regional    | benchtop oven                                  | toaster oven
brand       | the Breville Smart Oven                        | toaster oven
misspelling | toster oven                                    | toaster oven
hyponym     | pop-up toaster                                 | toaster
description | the thing that browns slices of bread          | toaster
brand       | the Dualit                                     | toaster
misspelling | toastr                                         | toaster
loanword    | grille-pain                                    | toaster
loanword    | torradeira                                     | toaster
hyponym     | electric kettle                                | kettle
regional    | electric jug                                   | kettle
description | what I boil water in for tea                   | kettle
misspelling | kettel                                         | kettle
loanword    | Wasserkocher                                   | kettle
loanword    | bouilloire                                     | kettle
loanword    | yakan                                          | kettle
synonym     | coffee cup                                     | mug
modifier    | the little blue mug by the sink                | mug
description | the ceramic cup with a handle                  | mug
misspelling | mugg                                           | mug
loanword    | caneca                                         | mug
synonym     | kitchen sink                                   | sink
hyponym     | double basin sink                              | sink
description | where I do the washing-up                      | sink
loanword    | fregadero                                      | sink
loanword    | évier                                          | sink
hyponym     | olive oil bottle                               | bottle
modifier    | the plastic bottle on the counter              | bottle
misspelling | bottel                                         | bottle
loanword    | botal                                          | bottle
synonym     | scrubber                                       | sponge
hyponym     | scrub sponge                                   | sponge
regional    | washing-up sponge                              | sponge
brand       | Scotch-Brite                                   | sponge
misspelling | spounge                                        | sponge
loanword    | Schwamm                                        | sponge
synonym     | dish drainer                                   | dish rack
synonym     | plate rack                                     | dish rack
regional    | draining rack                                  | dish rack
description | where washed plates drip dry                   | dish rack
variant     | dishrack                                       | dish rack
loanword    | égouttoir                                      | dish rack
regional    | overhead cupboard                              | wall cabinet
synonym     | upper cabinet                                  | wall cabinet
description | the cupboards hung above the worktop           | wall cabinet
variant     | wall-cabinet                                   | wall cabinet
synonym     | island counter                                 | kitchen island
description | the freestanding counter in the middle of the kitchen | kitchen island
misspelling | kitchen iland                                  | kitchen island
hyponym     | mixing bowl                                    | bowl
hyponym     | cereal bowl                                    | bowl
misspelling | bowel                                          | bowl
loanword    | Schüssel                                       | bowl
loanword    | chawan                                         | bowl
hyponym     | Granny Smith                                   | apple
hyponym     | Pink Lady                                      | apple
modifier    | the shiny red apple in the fruit bowl          | apple
loanword    | seb                                            | apple
loanword    | pomme                                          | apple
regional    | mobile                                         | cell phone
brand       | my Samsung Galaxy                              | cell phone
misspelling | cellphnoe                                      | cell phone
loanword    | keitai                                         | cell phone
hyponym     | cookbook                                       | book
hyponym     | recipe book                                    | book
hyponym     | paperback                                      | book
loanword    | livre                                          | book
regional    | kitchen roll                                   | paper towel
regional    | kitchen paper                                  | paper towel
brand       | the Bounty roll                                | paper towel
variant     | paper towels                                   | paper towel
hyponym     | tumbler                                        | glass
synonym     | drinking glass                                 | glass
modifier    | the empty water glass on the island            | glass
loanword    | gilas                                          | glass
hyponym     | bar stool                                      | stool
description | the backless seat at the breakfast counter     | stool
misspelling | stoool                                         | stool
loanword    | taburete                                       | stool
regional    | settee                                         | couch
regional    | lounge                                         | couch
misspelling | cuoch                                          | couch
synonym     | throw pillow                                   | pillow
regional    | scatter cushion                                | pillow
modifier    | the mustard cushion on the settee              | pillow
hyponym     | area rug                                       | rug
synonym     | carpet runner                                  | rug
modifier    | the woven mat under the coffee table           | rug
loanword    | alfombra                                       | rug
regional    | cocktail table                                 | coffee table
description | the low table in front of the couch            | coffee table
misspelling | cofe table                                     | coffee table
regional    | clicker                                        | remote control
regional    | doofer                                         | remote control
synonym     | TV remote                                      | remote control
misspelling | remot control                                  | remote control
loanword    | rimokon                                        | remote control
loanword    | Fernbedienung                                  | remote control
hyponym     | tealight                                       | candle
hyponym     | scented candle                                 | candle
brand       | the Yankee Candle jar                          | candle
loanword    | vela                                           | candle
synonym     | TV unit                                        | tv stand
regional    | entertainment centre                           | tv stand
synonym     | media cabinet                                  | tv stand
regional    | telly                                          | television set
hyponym     | flat-screen TV                                 | television set
brand       | the LG OLED                                    | television set
variant     | T.V. set                                       | television set
loanword    | televisore                                     | television set
synonym     | easy chair                                     | armchair
hyponym     | wing chair                                     | armchair
description | the padded seat for one with arms              | armchair
regional    | end table                                      | side table
regional    | occasional table                               | side table
hyponym     | table lamp                                     | lamp
hyponym     | floor lamp                                     | lamp
modifier    | the brass reading lamp                         | lamp
synonym     | houseplant                                     | potted plant
regional    | pot plant                                      | potted plant
hyponym     | spider plant                                   | potted plant
modifier    | the herb pot on the windowsill                 | potted plant
misspelling | poted plant                                    | potted plant
description | the shelves where the cookbooks stand          | bookshelf
variant     | book-shelf                                     | bookshelf
regional    | drapes                                         | curtain
hyponym     | net curtain                                    | curtain
modifier    | the checked curtains over the window           | curtain
misspelling | curtian                                        | curtain
loanword    | parda                                          | curtain
hyponym     | watercolour                                    | picture
synonym     | wall art                                       | picture
hyponym     | framed print                                   | picture
regional    | pedal bin                                      | trash can
regional    | kitchen bin                                    | trash can
regional    | garbage pail                                   | trash can
description | where the food scraps and wrappers go          | trash can
misspelling | trash cna                                      | trash can
loanword    | cubo de basura                                 | trash can
hyponym     | wall clock                                     | clock
synonym     | timepiece                                      | clock
misspelling | clokc                                          | clock
loanword    | Uhr                                            | clock
loanword    | tokei                                          | clock
hypernym    | fruit                                          | apple
hypernym    | window covering                                | curtain
hypernym    | floor covering                                 | rug
""",
    "openoffice": """
hyponym     | hot desk                                       | desk
hyponym     | cubicle desk                                   | desk
modifier    | my desk by the window with the two screens     | desk
misspelling | desck                                          | desk
loanword    | escrivaninha                                   | desk
loanword    | Schreibtisch                                   | desk
synonym     | external display                               | computer monitor
synonym     | PC screen                                      | computer monitor
brand       | the Dell monitor                               | computer monitor
hyponym     | ultrawide monitor                              | computer monitor
misspelling | computer moniter                               | computer monitor
loanword    | Bildschirm                                     | computer monitor
hyponym     | mechanical keyboard                            | keyboard
brand       | the Logitech K380                              | keyboard
modifier    | the wireless keyboard in front of the monitor  | keyboard
misspelling | keybaord                                       | keyboard
variant     | key board                                      | keyboard
loanword    | Tastatur                                       | keyboard
loanword    | teclado                                        | keyboard
hyponym     | wireless mouse                                 | computer mouse
hyponym     | trackball                                      | computer mouse
brand       | Logitech MX Master                             | computer mouse
description | the thing I click with next to the keyboard    | computer mouse
misspelling | computer mosue                                 | computer mouse
loanword    | souris                                         | computer mouse
synonym     | swivel chair                                   | office chair
synonym     | ergonomic chair                                | office chair
brand       | the Steelcase Leap                             | office chair
modifier    | the mesh chair on wheels at my desk            | office chair
misspelling | offcie chair                                   | office chair
loanword    | cadeira de escritório                          | office chair
synonym     | coffee mug                                     | mug
modifier    | my chipped tea mug                             | mug
description | the cup with a handle I drink coffee from      | mug
loanword    | Becher                                         | mug
regional    | mobile phone                                   | cell phone
brand       | Google Pixel                                   | cell phone
brand       | my iPhone 15                                   | cell phone
regional    | cellular                                       | cell phone
loanword    | Handy                                          | cell phone
loanword    | celular                                        | cell phone
brand       | Swingline                                      | stapler
regional    | stapling machine                               | stapler
description | the thing that clips sheets of paper together  | stapler
misspelling | stapeler                                       | stapler
loanword    | hochikisu                                      | stapler
loanword    | grampeador                                     | stapler
hypernym    | lamp                                           | desk lamp
synonym     | task light                                     | desk lamp
brand       | the Anglepoise                                 | desk lamp
modifier    | the bendy black lamp on my desk                | desk lamp
variant     | desklamp                                       | desk lamp
loanword    | lampe de bureau                                | desk lamp
hyponym     | water bottle                                   | bottle
hyponym     | soda bottle                                    | bottle
modifier    | the half-empty bottle of Coke                  | bottle
misspelling | botle                                          | bottle
synonym     | file cabinet                                   | filing cabinet
synonym     | file drawers                                   | filing cabinet
description | the metal drawers where we keep the files      | filing cabinet
misspelling | filling cabinet                                | filing cabinet
loanword    | schedario                                      | filing cabinet
variant     | book case                                      | bookshelf
modifier    | the shelves with the binders and manuals       | bookshelf
misspelling | boookshelf                                     | bookshelf
loanword    | Bücherregal                                    | bookshelf
modifier    | the cupboard with two doors                    | cabinet
regional    | stationery cupboard                            | cabinet
misspelling | cabinnet                                       | cabinet
hyponym     | laser printer                                  | printer
brand       | the Brother printer by the kitchen             | printer
brand       | the Epson                                      | printer
description | the machine I send documents to print          | printer
misspelling | pinter                                         | printer
loanword    | stampante                                      | printer
synonym     | dry erase board                                | whiteboard
synonym     | white board                                    | whiteboard
description | the board we draw diagrams on in meetings      | whiteboard
misspelling | whiteborad                                     | whiteboard
loanword    | lavagna bianca                                 | whiteboard
synonym     | water dispenser                                | water cooler
brand       | the Culligan                                   | water cooler
description | the machine with the big upside-down water jug | water cooler
variant     | watercooler                                    | water cooler
misspelling | water coller                                   | water cooler
loanword    | bebedouro                                      | water cooler
regional    | settee                                         | couch
hyponym     | loveseat                                       | couch
modifier    | the grey couch in the break area               | couch
loanword    | canapé                                         | couch
hyponym     | area rug                                       | rug
synonym     | carpet                                         | rug
misspelling | ruggs                                          | rug
loanword    | Teppich                                        | rug
regional    | cocktail table                                 | coffee table
description | the low table in front of the sofa             | coffee table
variant     | coffee-table                                   | coffee table
synonym     | periodical                                     | magazine
regional    | mag                                            | magazine
brand       | National Geographic                            | magazine
brand       | the latest Wired                               | magazine
modifier    | the glossy magazine on the coffee table        | magazine
misspelling | magzine                                        | magazine
loanword    | rivista                                        | magazine
synonym     | office plant                                   | potted plant
hyponym     | snake plant                                    | potted plant
hyponym     | ZZ plant                                       | potted plant
hyponym     | rubber plant                                   | potted plant
misspelling | potted plnat                                   | potted plant
loanword    | vaso de planta                                 | potted plant
regional    | waste bin                                      | trash can
regional    | wastepaper basket                              | trash can
regional    | dustbin                                        | trash can
hyponym     | recycling bin                                  | trash can
variant     | trashcan                                       | trash can
loanword    | lixeira                                        | trash can
synonym     | meeting table                                  | conference table
synonym     | boardroom table                                | conference table
description | the long table in the meeting room             | conference table
misspelling | confrence table                                | conference table
loanword    | mesa de reuniones                              | conference table
hyponym     | stacking chair                                 | chair
hyponym     | folding chair                                  | chair
modifier    | the plastic chair by the whiteboard            | chair
variant     | chairs                                         | chair
loanword    | sedia                                          | chair
brand       | ThinkPad                                       | laptop
brand       | MacBook Air                                    | laptop
hyponym     | ultrabook                                      | laptop
misspelling | lapotp                                         | laptop
loanword    | portátil                                       | laptop
synonym     | notepad                                        | notebook
regional    | jotter                                         | notebook
regional    | exercise book                                  | notebook
brand       | the Moleskine                                  | notebook
hyponym     | spiral-bound notebook                          | notebook
misspelling | notbook                                        | notebook
loanword    | caderno                                        | notebook
synonym     | coat stand                                     | coat rack
synonym     | hat stand                                      | coat rack
regional    | hall tree                                      | coat rack
description | where we hang our jackets by the door          | coat rack
variant     | coatrack                                       | coat rack
loanword    | appendiabiti                                   | coat rack
regional    | drapes                                         | curtain
hyponym     | blackout curtains                              | curtain
misspelling | curtin                                         | curtain
hyponym     | wall clock                                     | clock
modifier    | the round clock above the door                 | clock
loanword    | orologio                                       | clock
modifier    | rucksack for my laptop                         | backpack
brand       | Herschel backpack                              | backpack
description | the bag I wear on both shoulders               | backpack
misspelling | bagpack                                        | backpack
loanword    | mochila                                        | backpack
hypernym    | bag                                            | backpack
hypernym    | window dressing                                | curtain
hypernym    | timepiece                                      | clock
""",
    "apartment": """
hyponym     | queen-size bed                                 | bed
hyponym     | single bed                                     | bed
description | the thing I sleep on                           | bed
misspelling | bedf                                           | bed
loanword    | beddo                                          | bed
loanword    | letto                                          | bed
synonym     | bed pillow                                     | pillow
modifier    | the feather pillow on the bed                  | pillow
misspelling | pillw                                          | pillow
loanword    | takiya                                         | pillow
loanword    | travesseiro                                    | pillow
regional    | bedside table                                  | nightstand
regional    | bedside cabinet                                | nightstand
synonym     | night table                                    | nightstand
variant     | night stand                                    | nightstand
loanword    | Nachttisch                                     | nightstand
hyponym     | bedside lamp                                   | lamp
hyponym     | floor lamp                                     | lamp
description | the light I read by at night                   | lamp
misspelling | lampp                                          | lamp
loanword    | luminária                                      | lamp
hypernym    | clock                                          | alarm clock
hyponym     | radio alarm                                    | alarm clock
description | the clock that wakes me up in the morning      | alarm clock
misspelling | alarm clok                                     | alarm clock
variant     | alarm-clock                                    | alarm clock
loanword    | Wecker                                         | alarm clock
loanword    | despertador                                    | alarm clock
hyponym     | hardback                                       | book
hyponym     | novel                                          | book
modifier    | the thick book on the nightstand               | book
loanword    | kitaab                                         | book
loanword    | libro                                          | book
synonym     | glasses                                        | eyeglasses
regional    | spectacles                                     | eyeglasses
regional    | specs                                          | eyeglasses
hyponym     | reading glasses                                | eyeglasses
hyponym     | bifocals                                       | eyeglasses
misspelling | eye glases                                     | eyeglasses
loanword    | chashma                                        | eyeglasses
loanword    | óculos                                         | eyeglasses
regional    | closet                                         | wardrobe
synonym     | armoire                                        | wardrobe
description | the tall cupboard with a clothes rail inside   | wardrobe
misspelling | wardrope                                       | wardrobe
loanword    | armadio                                        | wardrobe
synonym     | chest of drawers                               | dresser
regional    | tallboy                                        | dresser
regional    | bureau                                         | dresser
description | the low unit with drawers for my socks and shirts | dresser
misspelling | dreser                                         | dresser
loanword    | cômoda                                         | dresser
loanword    | Kommode                                        | dresser
regional    | telly                                          | television set
synonym     | flatscreen TV                                  | television set
brand       | the Samsung Frame                              | television set
description | the screen we watch films on                   | television set
loanword    | terebi                                         | television set
regional    | clicker                                        | remote control
synonym     | TV remote                                      | remote control
regional    | zapper                                         | remote control
misspelling | remote contol                                  | remote control
variant     | remote-control                                 | remote control
loanword    | telecomando                                    | remote control
hyponym     | wall mirror                                    | mirror
hyponym     | full-length mirror                             | mirror
misspelling | miror                                          | mirror
loanword    | Spiegel                                        | mirror
loanword    | kagami                                         | mirror
hyponym     | hallway runner                                 | rug
hyponym     | Persian rug                                    | rug
modifier    | the shaggy white rug by the bed                | rug
variant     | rugs                                           | rug
loanword    | tapete                                         | rug
regional    | hamper                                         | laundry basket
regional    | washing basket                                 | laundry basket
description | where the dirty washing goes                   | laundry basket
misspelling | laundary basket                                | laundry basket
loanword    | panier à linge                                 | laundry basket
hyponym     | sneaker                                        | shoe
regional    | trainers                                       | shoe
hyponym     | loafer                                         | shoe
hyponym     | high heels                                     | shoe
brand       | my Nike Air Max                                | shoe
hypernym    | footwear                                       | shoe
misspelling | shoo                                           | shoe
variant     | Shoes                                          | shoe
loanword    | zapato                                         | shoe
loanword    | joota                                          | shoe
regional    | towel rail                                     | towel rack
hyponym     | heated towel rail                              | towel rack
synonym     | towel bar                                      | towel rack
description | the bar on the bathroom wall I hang towels on  | towel rack
variant     | towel-rack                                     | towel rack
hyponym     | bath towel                                     | towel
hyponym     | bath sheet                                     | towel
modifier    | the fluffy blue towel on the rail              | towel
misspelling | towl                                           | towel
loanword    | Handtuch                                       | towel
regional    | drapes                                         | curtain
hyponym     | sheer curtains                                 | curtain
modifier    | the long velvet curtains in the living area    | curtain
loanword    | rideau                                         | curtain
loanword    | kāten                                          | curtain
regional    | fridge freezer                                 | refrigerator
brand       | the Frigidaire                                 | refrigerator
description | where the cold drinks and leftovers are kept   | refrigerator
misspelling | refigerator                                    | refrigerator
loanword    | frigo                                          | refrigerator
loanword    | nevera                                         | refrigerator
regional    | base cupboard                                  | kitchen cabinet
modifier    | the cupboard under the counter                 | kitchen cabinet
variant     | kitchen-cabinet                                | kitchen cabinet
regional    | kitchen worktop                                | countertop
regional    | kitchen bench                                  | countertop
misspelling | countertp                                      | countertop
synonym     | microwave oven                                 | microwave
regional    | the nuker                                      | microwave
misspelling | micorwave                                      | microwave
loanword    | micro-ondes                                    | microwave
hyponym     | four-slice toaster                             | toaster
brand       | the Russell Hobbs toaster                      | toaster
misspelling | toster                                         | toaster
loanword    | tostapane                                      | toaster
hyponym     | electric kettle                                | kettle
hyponym     | whistling kettle                               | kettle
modifier    | the stainless kettle on the counter            | kettle
loanword    | chaleira                                       | kettle
synonym     | coffee cup                                     | mug
hyponym     | travel mug                                     | mug
variant     | mugs                                           | mug
loanword    | Tasse                                          | mug
regional    | chopping board                                 | cutting board
synonym     | bread board                                    | cutting board
description | the wooden board I chop onions on              | cutting board
variant     | cuttingboard                                   | cutting board
loanword    | tagliere                                       | cutting board
loanword    | tábua de cortar                                | cutting board
hyponym     | dining table                                   | table
hyponym     | kitchen table                                  | table
description | where we eat dinner                            | table
loanword    | mesa de jantar                                 | table
hyponym     | dining chair                                   | chair
modifier    | the wooden chair at the dining table           | chair
misspelling | chari                                          | chair
loanword    | chaise                                         | chair
hyponym     | soup bowl                                      | bowl
hyponym     | salad bowl                                     | bowl
loanword    | katori                                         | bowl
hyponym     | Fuji apple                                     | apple
modifier    | the green apple on the table                   | apple
misspelling | aple                                           | apple
loanword    | maçã                                           | apple
loanword    | ringo                                          | apple
hyponym     | wine bottle                                    | bottle
modifier    | the glass bottle on the counter                | bottle
loanword    | Flasche                                        | bottle
synonym     | easy chair                                     | armchair
hyponym     | recliner                                       | armchair
misspelling | armchar                                        | armchair
loanword    | poltrona                                       | armchair
regional    | occasional table                               | side table
description | the small table beside the armchair            | side table
variant     | side-table                                     | side table
loanword    | table d'appoint                                | side table
synonym     | houseplant                                     | potted plant
hyponym     | peace lily in a pot                            | potted plant
hyponym     | bonsai                                         | potted plant
loanword    | gamla                                          | potted plant
description | where I keep my novels                         | bookshelf
misspelling | bookshelve                                     | bookshelf
brand       | my Eastpak                                     | backpack
regional    | haversack                                      | backpack
misspelling | backpac                                        | backpack
loanword    | zaino                                          | backpack
hypernym    | fruit                                          | apple
hypernym    | eyewear                                        | eyeglasses
hypernym    | bag                                            | backpack
hypernym    | floor covering                                 | rug
""",
    "coco": """
synonym     | pedestrian                                     | person
regional    | bloke                                          | person
hyponym     | toddler                                        | person
modifier    | old man with a walking stick                   | person
hypernym    | human being                                    | person
loanword    | aadmi                                          | person
regional    | push bike                                      | bicycle
regional    | cycle                                          | bicycle
hyponym     | road bike                                      | bicycle
hyponym     | BMX                                            | bicycle
brand       | a Brompton                                     | bicycle
misspelling | bicylce                                        | bicycle
loanword    | saikil                                         | bicycle
hyponym     | hatchback                                      | car
regional    | estate car                                     | car
hyponym     | sedan                                          | car
brand       | Toyota Corolla                                 | car
modifier    | the red car parked on the street               | car
loanword    | coche                                          | car
brand       | Harley-Davidson                                | motorcycle
hyponym     | dirt bike                                      | motorcycle
misspelling | motorcyle                                      | motorcycle
variant     | motor cycle                                    | motorcycle
loanword    | ootobai                                        | motorcycle
synonym     | airliner                                       | airplane
hyponym     | jumbo jet                                      | airplane
brand       | Boeing 747                                     | airplane
description | the passenger jet taking off                   | airplane
loanword    | hikouki                                        | airplane
hyponym     | double-decker                                  | bus
regional    | coach                                          | bus
hyponym     | school bus                                     | bus
hyponym     | minibus                                        | bus
misspelling | buss                                           | bus
loanword    | autobús                                        | bus
synonym     | locomotive                                     | train
hyponym     | freight train                                  | train
hyponym     | bullet train                                   | train
brand       | Amtrak                                         | train
loanword    | shinkansen                                     | train
regional    | eighteen-wheeler                               | truck
hyponym     | pickup truck                                   | truck
hyponym     | dump truck                                     | truck
misspelling | truk                                           | truck
loanword    | camión                                         | truck
hyponym     | sailboat                                       | boat
hyponym     | rowing boat                                    | boat
hyponym     | dinghy                                         | boat
hyponym     | yacht                                          | boat
misspelling | boaat                                          | boat
loanword    | naav                                           | boat
synonym     | traffic signal                                 | traffic light
regional    | stoplight                                      | traffic light
regional    | traffic robot                                  | traffic light
variant     | traffic-lights                                 | traffic light
loanword    | semáforo                                       | traffic light
regional    | fireplug                                       | fire hydrant
synonym     | hydrant                                        | fire hydrant
modifier    | the yellow hydrant on the pavement             | fire hydrant
misspelling | fire hidrant                                   | fire hydrant
modifier    | the red octagonal STOP sign                    | stop sign
description | the red sign that tells cars to halt           | stop sign
variant     | stop-sign                                      | stop sign
loanword    | señal de alto                                  | stop sign
regional    | parking metre                                  | parking meter
description | the coin machine at the kerb for parking       | parking meter
misspelling | parking metter                                 | parking meter
loanword    | parcmètre                                      | parking meter
hyponym     | park bench                                     | bench
hyponym     | pew                                            | bench
modifier    | the wooden bench in the garden                 | bench
loanword    | benchi                                         | bench
hyponym     | pigeon                                         | bird
hyponym     | seagull                                        | bird
hyponym     | sparrow                                        | bird
hyponym     | parrot                                         | bird
loanword    | chidiya                                        | bird
regional    | moggy                                          | cat
hyponym     | tabby                                          | cat
synonym     | kitty                                          | cat
hyponym     | kitten                                         | cat
loanword    | neko                                           | cat
synonym     | pooch                                          | dog
hyponym     | Labrador                                       | dog
hyponym     | German shepherd                                | dog
hyponym     | puppy                                          | dog
loanword    | kutta                                          | dog
hyponym     | pony                                           | horse
hyponym     | stallion                                       | horse
hyponym     | foal                                           | horse
loanword    | ghoda                                          | horse
hyponym     | lamb                                           | sheep
hyponym     | ewe                                            | sheep
hyponym     | ram                                            | sheep
loanword    | hitsuji                                        | sheep
hypernym    | cattle                                         | cow
hyponym     | calf                                           | cow
hyponym     | heifer                                         | cow
hyponym     | bull                                           | cow
loanword    | gaay                                           | cow
modifier    | the baby elephant with its mother              | elephant
misspelling | elefant                                        | elephant
variant     | Elephants                                      | elephant
loanword    | haathi                                         | elephant
hyponym     | grizzly                                        | bear
hyponym     | polar bear                                     | bear
hyponym     | brown bear                                     | bear
loanword    | kuma                                           | bear
description | the striped horse-like animal                  | zebra
variant     | zebras                                         | zebra
misspelling | zeebra                                         | zebra
loanword    | shimauma                                       | zebra
description | the tall spotted animal with a long neck       | giraffe
misspelling | girafe                                         | giraffe
loanword    | kirin                                          | giraffe
regional    | bergen                                         | backpack
hyponym     | hiking pack                                    | backpack
misspelling | backpakc                                       | backpack
synonym     | parasol                                        | umbrella
hyponym     | golf umbrella                                  | umbrella
regional    | gamp                                           | umbrella
loanword    | Regenschirm                                    | umbrella
regional    | purse                                          | handbag
hyponym     | clutch bag                                     | handbag
hyponym     | tote bag                                       | handbag
brand       | Louis Vuitton bag                              | handbag
loanword    | sac à main                                     | handbag
hyponym     | bow tie                                        | tie
hyponym     | cravat                                         | tie
loanword    | corbata                                        | tie
synonym     | luggage                                        | suitcase
regional    | trolley bag                                    | suitcase
regional    | wheelie case                                   | suitcase
hyponym     | carry-on                                       | suitcase
brand       | Samsonite                                      | suitcase
loanword    | Koffer                                         | suitcase
synonym     | flying disc                                    | frisbee
hyponym     | ultimate disc                                  | frisbee
brand       | Aerobie ring                                   | frisbee
variant     | Frisbees                                       | frisbee
modifier    | pair of downhill skis                          | skis
variant     | ski                                            | skis
loanword    | esquís                                         | skis
variant     | snow board                                     | snowboard
brand       | Burton board                                   | snowboard
misspelling | snowbord                                       | snowboard
hyponym     | soccer ball                                    | sports ball
hyponym     | basketball                                     | sports ball
hyponym     | volleyball                                     | sports ball
hyponym     | rugby ball                                     | sports ball
hyponym     | cricket ball                                   | sports ball
loanword    | pelota                                         | sports ball
hyponym     | box kite                                       | kite
description | the thing flying high on a string              | kite
loanword    | cerf-volant                                    | kite
brand       | Louisville Slugger                             | baseball bat
hyponym     | softball bat                                   | baseball bat
hypernym    | bat                                            | baseball bat
hyponym     | catcher's mitt                                 | baseball glove
synonym     | baseball mitt                                  | baseball glove
synonym     | fielder's glove                                | baseball glove
variant     | skate board                                    | skateboard
hyponym     | penny board                                    | skateboard
misspelling | skatebaord                                     | skateboard
variant     | surf board                                     | surfboard
hyponym     | shortboard                                     | surfboard
loanword    | prancha de surf                                | surfboard
variant     | tennis racquet                                 | tennis racket
synonym     | racquet                                        | tennis racket
brand       | Wilson racket                                  | tennis racket
loanword    | raqueta de tenis                               | tennis racket
hyponym     | beer bottle                                    | bottle
hyponym     | plastic water bottle                           | bottle
loanword    | botella                                        | bottle
synonym     | goblet                                         | wine glass
hyponym     | champagne flute                                | wine glass
description | the glass with a long stem                     | wine glass
loanword    | copa de vino                                   | wine glass
hyponym     | teacup                                         | cup
hyponym     | paper cup                                      | cup
hyponym     | mug                                            | cup
loanword    | kappu                                          | cup
hyponym     | dinner fork                                    | fork
misspelling | froks                                          | fork
loanword    | kaanta                                         | fork
hyponym     | steak knife                                    | knife
hyponym     | bread knife                                    | knife
hyponym     | chef's knife                                   | knife
loanword    | chaku                                          | knife
hyponym     | teaspoon                                       | spoon
hyponym     | tablespoon                                     | spoon
loanword    | chammach                                       | spoon
hyponym     | cereal bowl                                    | bowl
hyponym     | soup bowl                                      | bowl
loanword    | cuenco                                         | bowl
misspelling | bananna                                        | banana
variant     | Bananas                                        | banana
modifier    | the ripe yellow banana                         | banana
loanword    | kela                                           | banana
hyponym     | Golden Delicious                               | apple
hyponym     | Braeburn                                       | apple
loanword    | manzana                                        | apple
regional    | sarnie                                         | sandwich
regional    | butty                                          | sandwich
regional    | hoagie                                         | sandwich
hyponym     | BLT                                            | sandwich
hyponym     | club sandwich                                  | sandwich
misspelling | sandwitch                                      | sandwich
loanword    | bocadillo                                      | sandwich
hyponym     | navel orange                                   | orange
hyponym     | blood orange                                   | orange
misspelling | ornage                                         | orange
loanword    | santra                                         | orange
regional    | calabrese                                      | broccoli
misspelling | brocoli                                        | broccoli
modifier    | a head of broccoli                             | broccoli
loanword    | brócoli                                        | broccoli
hyponym     | baby carrots                                   | carrot
misspelling | carot                                          | carrot
loanword    | gajar                                          | carrot
synonym     | frankfurter                                    | hot dog
regional    | wiener                                         | hot dog
hyponym     | chili dog                                      | hot dog
variant     | hotdog                                         | hot dog
loanword    | perro caliente                                 | hot dog
hyponym     | margherita                                     | pizza
hyponym     | pepperoni pizza                                | pizza
brand       | Domino's                                       | pizza
modifier    | a slice of pizza                               | pizza
misspelling | piza                                           | pizza
hyponym     | cruller                                        | donut
brand       | Krispy Kreme                                   | donut
modifier    | the glazed ring with sprinkles                 | donut
loanword    | dōnatsu                                        | donut
synonym     | gateau                                         | cake
hyponym     | birthday cake                                  | cake
hyponym     | cheesecake                                     | cake
hyponym     | sponge cake                                    | cake
loanword    | Kuchen                                         | cake
hyponym     | rocking chair                                  | chair
hyponym     | dining chair                                   | chair
loanword    | silla                                          | chair
regional    | settee                                         | couch
hyponym     | sectional sofa                                 | couch
loanword    | divano                                         | couch
synonym     | houseplant                                     | potted plant
regional    | pot plant                                      | potted plant
loanword    | maceta                                         | potted plant
hyponym     | double bed                                     | bed
hyponym     | bunk bed                                       | bed
loanword    | cama                                           | bed
synonym     | kitchen table                                  | dining table
synonym     | dinner table                                   | dining table
description | the table we eat our meals at                  | dining table
variant     | dining-table                                   | dining table
loanword    | mesa de comedor                                | dining table
regional    | WC                                             | toilet
synonym     | lavatory                                       | toilet
regional    | bog                                            | toilet
synonym     | toilet bowl                                    | toilet
loanword    | inodoro                                        | toilet
regional    | goggle box                                     | tv
hyponym     | flat-screen TV                                 | tv
loanword    | televisión                                     | tv
brand       | MacBook                                        | laptop
brand       | Dell XPS                                       | laptop
synonym     | notebook PC                                    | laptop
loanword    | portátil                                       | laptop
hyponym     | optical mouse                                  | mouse
loanword    | souris                                         | mouse
regional    | clicker                                        | remote
regional    | zapper                                         | remote
loanword    | mando a distancia                              | remote
hyponym     | QWERTY keyboard                                | keyboard
loanword    | Tastatur                                       | keyboard
synonym     | smartphone                                     | cell phone
variant     | cellphone                                      | cell phone
brand       | iPhone                                         | cell phone
loanword    | móvil                                          | cell phone
loanword    | microondas                                     | microwave
regional    | cooker                                         | oven
hyponym     | convection oven                                | oven
hyponym     | wall oven                                      | oven
loanword    | Backofen                                       | oven
hyponym     | pop-up toaster                                 | toaster
loanword    | tostadora                                      | toaster
regional    | washbasin                                      | sink
hyponym     | kitchen sink                                   | sink
loanword    | lavabo                                         | sink
regional    | icebox                                         | refrigerator
hyponym     | fridge-freezer                                 | refrigerator
loanword    | Kühlschrank                                    | refrigerator
hyponym     | novel                                          | book
hyponym     | textbook                                       | book
hyponym     | paperback                                      | book
loanword    | kitaab                                         | book
hyponym     | grandfather clock                              | clock
hyponym     | alarm clock                                    | clock
loanword    | ghadi                                          | clock
hyponym     | flower vase                                    | vase
loanword    | florero                                        | vase
synonym     | shears                                         | scissors
modifier    | pair of scissors                               | scissors
variant     | scissor                                        | scissors
loanword    | hasami                                         | scissors
synonym     | stuffed bear                                   | teddy bear
hyponym     | plush bear                                     | teddy bear
loanword    | nounours                                       | teddy bear
synonym     | blow dryer                                     | hair drier
variant     | hairdryer                                      | hair drier
brand       | Dyson Supersonic                               | hair drier
loanword    | sèche-cheveux                                  | hair drier
hyponym     | electric toothbrush                            | toothbrush
brand       | Oral-B                                         | toothbrush
variant     | tooth brush                                    | toothbrush
loanword    | Zahnbürste                                     | toothbrush
hypernym    | feline                                         | cat
hypernym    | canine                                         | dog
hypernym    | equine                                         | horse
hypernym    | bovine                                         | cow
hypernym    | citrus fruit                                   | orange
hypernym    | root vegetable                                 | carrot
hypernym    | pachyderm                                      | elephant
hypernym    | neckwear                                       | tie
hypernym    | brassica                                       | broccoli
""",
}

# kind | query  (none of the scene's classes is what the query names)
_PROBES: dict[str, str] = {
    "office": """
shares-word | desk fan
shares-word | desk calendar
shares-word | table tennis paddle
shares-word | chair mat
shares-word | water cooler
shares-word | bottle opener
shares-word | whiteboard eraser
shares-word | trash compactor
shares-word | plant mister
shares-word | office phone
near        | paper shredder
near        | flatbed scanner
near        | projector
near        | laptop
near        | computer keyboard
near        | stool
near        | corkboard
near        | chalkboard
near        | briefcase
near        | coffee mug
near        | smartphone
near        | safe
near        | chandelier
near        | magazine rack
other       | fire extinguisher
other       | umbrella
other       | wall clock
other       | calculator
other       | stapler
other       | coffee machine
other       | radiator
other       | window blind
other       | headphones
other       | wifi router
other       | globe
other       | extension cord
""",
    "living": """
shares-word | guitar amp
shares-word | guitar pick
shares-word | coffee maker
shares-word | tv aerial
shares-word | foosball table
shares-word | sofa throw blanket
shares-word | bookshelf speaker
shares-word | music stand
shares-word | picture book
shares-word | plant food
near        | pouffe
near        | footstool
near        | bean bag
near        | ukulele
near        | violin
near        | piano
near        | sculpture
near        | wall mirror
near        | fireplace
near        | candle
near        | fruit bowl
near        | record player
near        | soundbar
near        | game console
near        | dining table
near        | hammock
other       | cat
other       | umbrella
other       | clock
other       | rug
other       | curtains
other       | laptop
other       | board game
other       | vacuum cleaner
other       | telephone
other       | wine glass
""",
    "bedroom": """
shares-word | sleeping bag
shares-word | tea bag
shares-word | sports trophy
shares-word | hot water bottle
shares-word | water pistol
shares-word | mirror ball
shares-word | laundry detergent
shares-word | picnic basket
shares-word | desk fan
shares-word | laptop stand
near        | hammock
near        | teddy bear
near        | chest of drawers
near        | stool
near        | suitcase
near        | briefcase
near        | handbag
near        | tablet
near        | desktop computer
near        | coffee mug
near        | picture frame
near        | bookshelf
near        | clothes rack
near        | shoe rack
near        | ironing board
other       | alarm clock
other       | slippers
other       | guitar
other       | television
other       | rug
other       | curtains
other       | phone charger
other       | hairbrush
other       | jewellery box
other       | radiator
other       | umbrella
""",
    "kitchen": """
shares-word | bottle opener
shares-word | apple corer
shares-word | kitchen scale
shares-word | coffee grinder
shares-word | glass jar
shares-word | mug tree
shares-word | candle snuffer
shares-word | phone charger
shares-word | sink plunger
shares-word | oven glove
shares-word | paper plate
shares-word | dish soap
shares-word | tv tray
shares-word | remote control car
shares-word | trash compactor
near        | dishwasher
near        | chest freezer
near        | blender
near        | food processor
near        | air fryer
near        | coffee maker
near        | rice cooker
near        | slow cooker
near        | teapot
near        | frying pan
near        | dinner plate
near        | water pitcher
near        | pear
near        | orange
near        | tablet
near        | magazine
near        | paper napkin
near        | bench
near        | ottoman
near        | window blinds
near        | mirror
near        | kitchen timer
near        | wristwatch
near        | rolling pin
other       | ironing board
other       | broom
other       | mop
other       | vacuum cleaner
other       | cat
other       | umbrella
other       | guitar
other       | laptop
other       | cheese grater
other       | whisk
other       | colander
other       | spatula
other       | tin opener
other       | egg carton
other       | banana
other       | high chair
""",
    "openoffice": """
shares-word | mouse trap
shares-word | mouse mat
shares-word | desk phone
shares-word | coffee machine
shares-word | magazine rack
shares-word | coat hanger
shares-word | water fountain
shares-word | phone booth
shares-word | conference phone
shares-word | bottle opener
shares-word | digital piano keyboard
shares-word | server rack
shares-word | chair mat
shares-word | trash compactor
near        | projector
near        | paper shredder
near        | document scanner
near        | flip chart
near        | corkboard
near        | in-tray
near        | bean bag
near        | stool
near        | bench
near        | tablet
near        | desktop tower
near        | headset
near        | webcam
near        | vending machine
near        | umbrella stand
near        | briefcase
near        | newspaper
near        | ring binder
near        | sticky notes
near        | hole punch
near        | tape dispenser
near        | wall calendar
near        | wristwatch
other       | fire extinguisher
other       | fridge
other       | microwave
other       | ceiling fan
other       | television
other       | guitar
other       | first aid kit
other       | umbrella
other       | bicycle
other       | wifi router
other       | vacuum cleaner
other       | pizza box
""",
    "apartment": """
shares-word | shoe horn
shares-word | shoe polish
shares-word | table tennis bat
shares-word | bottle brush
shares-word | apple peeler
shares-word | mirror ball
shares-word | laundry detergent
shares-word | board game
shares-word | ironing board
shares-word | kitchen scale
shares-word | kitchen timer
shares-word | remote control car
near        | sofa
near        | hammock
near        | stool
near        | bench
near        | socks
near        | tablet
near        | magazine
near        | wristwatch
near        | radio
near        | chest freezer
near        | dishwasher
near        | oven
near        | blender
near        | coffee maker
near        | teapot
near        | dinner plate
near        | wine glass
near        | pear
near        | suitcase
near        | handbag
near        | window blinds
near        | coat rack
near        | bathrobe
near        | vase
near        | picture frame
other       | bathtub
other       | toilet
other       | shower
other       | washing machine
other       | vacuum cleaner
other       | umbrella
other       | guitar
other       | cat
other       | bicycle
other       | laptop
other       | ceiling fan
other       | radiator
other       | candle
other       | trash can
other       | sink
""",
    "coco": """
shares-word | bottle opener
shares-word | dog collar
shares-word | cat flap
shares-word | bus stop
shares-word | train ticket
shares-word | car key
shares-word | fire extinguisher
shares-word | traffic cone
shares-word | tie clip
shares-word | pizza cutter
shares-word | cake stand
shares-word | hot tub
shares-word | baseball cap
shares-word | tennis net
shares-word | bird feeder
shares-word | horse trailer
shares-word | cow bell
shares-word | bear trap
shares-word | umbrella stand
shares-word | knife block
shares-word | spoon rest
shares-word | toilet brush
shares-word | phone charger
shares-word | mouse trap
shares-word | wine rack
shares-word | orange juice
shares-word | apple pie
shares-word | chair lift
shares-word | hair clip
shares-word | skateboard ramp
shares-word | snowboard boots
shares-word | baseball helmet
near        | helicopter
near        | tractor
near        | kick scooter
near        | unicycle
near        | hot-air balloon
near        | goat
near        | deer
near        | donkey
near        | bison
near        | rhinoceros
near        | hippo
near        | koala
near        | wolf
near        | fox
near        | okapi
near        | wallet
near        | scarf
near        | burrito
near        | bagel
near        | croissant
near        | cookie
near        | pear
near        | lemon
near        | cauliflower
near        | parsnip
near        | chopsticks
near        | tongs
near        | plate
near        | teapot
near        | desk
near        | bathtub
near        | tablet
near        | trackpad
near        | gamepad
near        | typewriter
near        | dishwasher
near        | blender
near        | chest freezer
near        | magazine
near        | wristwatch
near        | razor
near        | curling iron
near        | doll
near        | hockey stick
near        | cricket bat
near        | boxing glove
near        | ice skates
near        | sledge
near        | wakeboard
near        | badminton racket
near        | shuttlecock
near        | balloon
other       | guitar
other       | piano
other       | drum kit
other       | pen
other       | calculator
other       | camera
other       | sunhat
other       | ladder
other       | tent
other       | mailbox
other       | street lamp
other       | wheelbarrow
other       | lawn mower
other       | broom
other       | bucket
other       | candle
other       | blanket
other       | curtain
other       | stapler
other       | globe
other       | flag
other       | statue
""",
}


def blind_pairs() -> list[BlindPair]:
    """Every (scene, query, intended class, kind), in file order."""
    return pairs_from(_PAIRS)


def blind_probes() -> list[BlindProbe]:
    """Every absent-object probe (scene, query, kind): no class of that scene is what the query names."""
    return probes_from(_PROBES)


def half_of(scene: str, query: str) -> str:
    """'blind5-A' or 'blind5-B', by the parity of sha1("round5|scene|query")'s first byte: fixed before any result
    (salted, so the halves are not those of the earlier rounds' hashes)."""
    return hashed_half(scene, query, salt="round5", halves=("blind5-A", "blind5-B"))
