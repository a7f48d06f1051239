"""The BLIND held-back paraphrase set of round 7 (issue 16): (scene, query, intended class) pairs and absent probes.

Written by hand, in one sitting, as users of a home/office robot would type them, by an engineer (a helper session)
who saw neither the matcher (mapper/vocab), its vocabulary program (scripts/make_vocab.py), bench/RESULTS.md, nor the
tables of the earlier sets (bench/_paraphrase_pairs.py, bench/_paraphrase_fresh.py and the blind sets of rounds 3,
4 and 5); only the interface of bench/_paraphrase_blind.py (its header and its helper functions) and the scene labels
were shown. Committed before anything was run against it: neither the benchmark nor the matcher has seen it.

Scenes: the simulator's three small rooms (office, living, bedroom), its three cluttered rooms (kitchen, openoffice,
apartment) and "coco", where all 80 COCO classes are present; the labels are round 4's (`SCENE_LABELS`). Every
pair's intended class is the one object class of that scene a neutral reader would pick (queries that could as well
name another class of the same scene were left out); every probe names a thing that none of the scene's classes is,
nor a part or the content of one.

Pair kinds: synonym, regional (British / American / Indian / Australian / Canadian / South African English), hypernym,
hyponym, brand (brand, model or genericised name), modifier (colour, material, size, place, other objects around the
head noun), description (a phrase saying what it is or does instead of its name), misspelling (typos as people make
them), variant (plural / case / hyphen / spacing / spelling), loanword (Spanish, French, German, Italian, Portuguese,
Dutch, Hindi in Latin script, Japanese in romaji; about a quarter of the pairs). Only a variant may be a label of its
scene spelled another way. Probe kinds: shares-word (contains a present class's word but names something else), near
(a near neighbour of a present class that is not it), other (plainly absent).

Halves: `half_of(scene, query)` is fixed by a hash salted "round7", never by an outcome; both halves ("blind6-A" and
"blind6-B") are held back, the split only lets a later round tune on one of them if it must.
"""
from __future__ import annotations

from ._paraphrase_blind import (PAIR_KINDS, PROBE_KINDS, BlindPair, BlindProbe, hashed_half, pairs_from,
                                probes_from)
from ._paraphrase_blind4 import SCENE_LABELS

__all__ = ["PAIR_KINDS", "PROBE_KINDS", "SCENE_LABELS", "BlindPair", "BlindProbe", "blind_pairs", "blind_probes",
           "half_of"]

# kind | query | intended class
_PAIRS: dict[str, str] = {
    "office": """
synonym     | writing desk                              | desk
hyponym     | sit-stand desk                            | desk
modifier    | the wooden desk under the window          | desk
misspelling | deks                                      | desk
loanword    | scrivania                                 | desk
synonym     | computer display                          | desktop monitor
regional    | VDU                                       | desktop monitor
brand       | Dell UltraSharp                           | desktop monitor
modifier    | the widescreen monitor on the desk        | desktop monitor
misspelling | desktop moniter                           | desktop monitor
loanword    | beeldscherm                               | desktop monitor
synonym     | swivel chair                              | office chair
hypernym    | seat                                      | office chair
brand       | Herman Miller Aeron                       | office chair
description | the chair with wheels                     | office chair
variant     | Office-Chair                              | office chair
loanword    | bureaustoel                               | office chair
synonym     | dry-erase board                           | whiteboard
modifier    | the big whiteboard on the wall            | whiteboard
description | the board you write on with markers       | whiteboard
misspelling | whitebord                                 | whiteboard
loanword    | tableau blanc                             | whiteboard
synonym     | book rack                                 | bookshelf
hypernym    | shelving                                  | bookshelf
brand       | IKEA Billy                                | bookshelf
modifier    | the shelf full of binders                 | bookshelf
variant     | Book-Shelf                                | bookshelf
loanword    | Bücherregal                               | bookshelf
synonym     | rucksack                                  | backpack
regional    | bookbag                                   | backpack
hypernym    | bag                                       | backpack
brand       | JanSport                                  | backpack
misspelling | backpak                                   | backpack
loanword    | rugzak                                    | backpack
synonym     | drinking bottle                           | water bottle
regional    | drink bottle                              | water bottle
brand       | Nalgene                                   | water bottle
modifier    | the steel bottle on the table             | water bottle
variant     | waterbottle                               | water bottle
loanword    | borraccia                                 | water bottle
brand       | iPad                                      | tablet
brand       | Galaxy Tab                                | tablet
description | the touchscreen device                    | tablet
modifier    | the tablet lying on the table             | tablet
misspelling | tabelt                                    | tablet
loanword    | tablette                                  | tablet
synonym     | houseplant                                | plant
hyponym     | fiddle-leaf fig                           | plant
description | the green thing in a pot                  | plant
variant     | plants                                    | plant
loanword    | shokubutsu                                | plant
synonym     | reading light                             | lamp
regional    | standard lamp                             | lamp
hyponym     | banker's lamp                             | lamp
misspelling | lmap                                      | lamp
loanword    | lampada                                   | lamp
hyponym     | conference table                          | table
modifier    | the round meeting table                   | table
loanword    | tafel                                     | table
synonym     | waste bin                                 | trash bin
regional    | dustbin                                   | trash bin
regional    | rubbish bin                               | trash bin
hyponym     | pedal bin                                 | trash bin
description | where I throw my rubbish                  | trash bin
variant     | trash-bin                                 | trash bin
loanword    | kachra dabba                              | trash bin
hyponym     | filing cabinet                            | cabinet
modifier    | the grey steel cabinet by the wall        | cabinet
misspelling | cabnet                                    | cabinet
loanword    | armario                                   | cabinet
hyponym     | laser printer                             | printer
brand       | HP LaserJet                               | printer
description | the machine that prints documents         | printer
misspelling | printr                                    | printer
loanword    | imprimante                                | printer
""",
    "living": """
synonym     | couch                                     | sofa
synonym     | settee                                    | sofa
regional    | chesterfield                              | sofa
regional    | davenport                                 | sofa
modifier    | the grey leather three-seater             | sofa
misspelling | sofaa                                     | sofa
loanword    | canapé                                    | sofa
synonym     | throw pillow                              | cushion
regional    | scatter cushion                           | cushion
description | the soft square thing you lean back on    | cushion
misspelling | cushon                                    | cushion
variant     | Cushions                                  | cushion
loanword    | coussin                                   | cushion
regional    | cocktail table                            | coffee table
modifier    | the glass table in the middle of the room | coffee table
description | the low table in front of the couch       | coffee table
misspelling | cofee table                               | coffee table
variant     | coffee-table                              | coffee table
loanword    | mesa de centro                            | coffee table
synonym     | media console                             | tv stand
regional    | TV unit                                   | tv stand
synonym     | entertainment center                      | tv stand
description | the piece of furniture the TV sits on     | tv stand
variant     | TV-stand                                  | tv stand
loanword    | meuble télé                               | tv stand
synonym     | television                                | tv
regional    | telly                                     | tv
brand       | Sony Bravia                               | tv
brand       | LG OLED                                   | tv
description | the thing we watch shows on               | tv
misspelling | telivision                                | tv
variant     | T.V.                                      | tv
loanword    | terebi                                    | tv
hyponym     | acoustic guitar                           | guitar
hypernym    | stringed instrument                       | guitar
brand       | Fender Stratocaster                       | guitar
modifier    | the guitar leaning on the wall            | guitar
misspelling | gitar                                     | guitar
loanword    | chitarra                                  | guitar
hyponym     | floor lamp                                | lamp
hypernym    | light                                     | lamp
modifier    | the reading lamp beside the sofa          | lamp
loanword    | Stehlampe                                 | lamp
synonym     | house plant                               | plant
hyponym     | rubber plant                              | plant
modifier    | the tall plant in the corner              | plant
loanword    | pianta                                    | plant
synonym     | bookcase                                  | bookshelf
brand       | Kallax                                    | bookshelf
misspelling | bookshlef                                 | bookshelf
loanword    | boekenkast                                | bookshelf
synonym     | easy chair                                | armchair
hyponym     | wingback chair                            | armchair
brand       | La-Z-Boy recliner                         | armchair
description | a padded chair for one with armrests      | armchair
variant     | arm chair                                 | armchair
loanword    | fauteuil                                  | armchair
synonym     | end table                                 | side table
regional    | lamp table                                | side table
modifier    | the small table next to the armchair      | side table
misspelling | side tabel                                | side table
loanword    | mesita auxiliar                           | side table
synonym     | flower vase                               | vase
modifier    | the vase of tulips                        | vase
description | what holds the flowers                    | vase
misspelling | vaze                                      | vase
loanword    | jarrón                                    | vase
synonym     | painting                                  | picture
synonym     | framed photo                              | picture
hypernym    | wall art                                  | picture
modifier    | the oil painting above the sofa           | picture
misspelling | pictuer                                   | picture
loanword    | tasveer                                   | picture
""",
    "bedroom": """
hyponym     | double bed                                | bed
hyponym     | queen-size bed                            | bed
description | the thing I sleep on                      | bed
variant     | BED                                       | bed
loanword    | cama                                      | bed
modifier    | the pillow on the bed                     | pillow
hyponym     | memory foam pillow                        | pillow
misspelling | pilow                                     | pillow
loanword    | oreiller                                  | pillow
synonym     | bedside table                             | nightstand
synonym     | night table                               | nightstand
regional    | bedside cabinet                           | nightstand
misspelling | nighstand                                 | nightstand
variant     | night stand                               | nightstand
loanword    | comodino                                  | nightstand
hyponym     | bedside lamp                              | lamp
hypernym    | light                                     | lamp
modifier    | the lamp on the bedside table             | lamp
loanword    | lampe de chevet                           | lamp
synonym     | closet                                    | wardrobe
regional    | almirah                                   | wardrobe
regional    | armoire                                   | wardrobe
brand       | IKEA Pax                                  | wardrobe
description | where my clothes hang                     | wardrobe
misspelling | wardrobr                                  | wardrobe
loanword    | guarda-roupa                              | wardrobe
regional    | study table                               | desk
synonym     | writing table                             | desk
modifier    | the desk where I do homework              | desk
loanword    | escrivaninha                              | desk
hypernym    | seat                                      | chair
modifier    | the wooden chair at the desk              | chair
misspelling | chiar                                     | chair
loanword    | kursi                                     | chair
synonym     | rucksack                                  | backpack
synonym     | daypack                                   | backpack
brand       | Eastpak                                   | backpack
variant     | back pack                                 | backpack
loanword    | sac à dos                                 | backpack
synonym     | gym bag                                   | sports bag
synonym     | duffel bag                                | sports bag
regional    | holdall                                   | sports bag
regional    | kit bag                                   | sports bag
brand       | Nike duffel                               | sports bag
loanword    | borsone                                   | sports bag
regional    | sipper                                    | water bottle
hypernym    | bottle                                    | water bottle
brand       | CamelBak bottle                           | water bottle
misspelling | water botle                               | water bottle
loanword    | suitou                                    | water bottle
synonym     | notebook computer                         | laptop
hypernym    | computer                                  | laptop
brand       | MacBook                                   | laptop
brand       | ThinkPad                                  | laptop
misspelling | labtop                                    | laptop
loanword    | ordinateur portable                       | laptop
synonym     | houseplant                                | plant
hyponym     | snake plant                               | plant
modifier    | the plant on the windowsill               | plant
loanword    | planta                                    | plant
synonym     | looking glass                             | mirror
hyponym     | full-length mirror                        | mirror
description | the thing I check my hair in              | mirror
misspelling | miror                                     | mirror
loanword    | sheesha                                   | mirror
regional    | hamper                                    | laundry basket
regional    | washing basket                            | laundry basket
modifier    | the wicker basket of dirty clothes        | laundry basket
variant     | laundry-basket                            | laundry basket
loanword    | Wäschekorb                                | laundry basket
""",
    "kitchen": """
synonym     | fridge                                    | refrigerator
regional    | icebox                                    | refrigerator
hyponym     | fridge-freezer                            | refrigerator
brand       | Frigidaire                                | refrigerator
description | where the milk is kept cold               | refrigerator
misspelling | refridgerator                             | refrigerator
loanword    | reizouko                                  | refrigerator
modifier    | the cupboard under the sink               | kitchen cabinet
modifier    | the lower cabinet below the counter       | kitchen cabinet
variant     | kitchen-cabinets                          | kitchen cabinet
loanword    | armario de cocina                         | kitchen cabinet
regional    | worktop                                   | countertop
regional    | benchtop                                  | countertop
synonym     | kitchen counter                           | countertop
modifier    | the granite counter by the window         | countertop
variant     | counter top                               | countertop
loanword    | encimera                                  | countertop
regional    | hob                                       | stove
regional    | cooktop                                   | stove
regional    | range                                     | stove
modifier    | the gas stove with four burners           | stove
description | the burners you cook on                   | stove
loanword    | fogão                                     | stove
regional    | tea towel                                 | towel
regional    | dish towel                                | towel
hyponym     | hand towel                                | towel
loanword    | tauliya                                   | towel
synonym     | microwave oven                            | microwave
brand       | Panasonic Inverter                        | microwave
description | the box that heats food up in a minute    | microwave
misspelling | microwve                                  | microwave
loanword    | magnetron                                 | microwave
synonym     | countertop oven                           | toaster oven
synonym     | mini oven                                 | toaster oven
regional    | OTG                                       | toaster oven
brand       | Breville Smart Oven                       | toaster oven
variant     | toaster-oven                              | toaster oven
hyponym     | pop-up toaster                            | toaster
brand       | Dualit                                    | toaster
description | the thing that browns slices of bread     | toaster
misspelling | tosater                                   | toaster
loanword    | grille-pain                               | toaster
hyponym     | electric kettle                           | kettle
regional    | electric jug                              | kettle
misspelling | kettel                                    | kettle
loanword    | yakan                                     | kettle
synonym     | coffee mug                                | mug
hypernym    | cup                                       | mug
description | the thing I drink my coffee from          | mug
loanword    | caneca                                    | mug
synonym     | kitchen sink                              | sink
hyponym     | farmhouse sink                            | sink
description | where I wash the dishes                   | sink
loanword    | gootsteen                                 | sink
modifier    | the plastic bottle on the counter         | bottle
hyponym     | wine bottle                               | bottle
variant     | bottles                                   | bottle
loanword    | Flasche                                   | bottle
hyponym     | scrub sponge                              | sponge
brand       | Scotch-Brite                              | sponge
misspelling | spounge                                   | sponge
loanword    | spugna                                    | sponge
synonym     | drying rack                               | dish rack
regional    | draining rack                             | dish rack
synonym     | dish drainer                              | dish rack
description | where the washed plates dry               | dish rack
loanword    | égouttoir                                 | dish rack
synonym     | upper cabinet                             | wall cabinet
regional    | overhead cupboard                         | wall cabinet
modifier    | the cabinet mounted above the counter     | wall cabinet
variant     | wall-cabinet                              | wall cabinet
loanword    | Hängeschrank                              | wall cabinet
synonym     | island                                    | kitchen island
regional    | island unit                               | kitchen island
description | the freestanding counter in the middle    | kitchen island
loanword    | îlot central                              | kitchen island
hyponym     | cereal bowl                               | bowl
modifier    | the white bowl on the island              | bowl
loanword    | katori                                    | bowl
hyponym     | Granny Smith                              | apple
hypernym    | fruit                                     | apple
misspelling | aple                                      | apple
loanword    | manzana                                   | apple
regional    | mobile                                    | cell phone
synonym     | smartphone                                | cell phone
brand       | iPhone                                    | cell phone
variant     | cellphone                                 | cell phone
loanword    | celular                                   | cell phone
hyponym     | cookbook                                  | book
hyponym     | paperback                                 | book
modifier    | the recipe book on the counter            | book
loanword    | livre                                     | book
regional    | kitchen roll                              | paper towel
regional    | kitchen paper                             | paper towel
brand       | Bounty                                    | paper towel
variant     | paper towels                              | paper towel
loanword    | Küchenrolle                               | paper towel
synonym     | tumbler                                   | glass
synonym     | drinking glass                            | glass
hyponym     | highball glass                            | glass
loanword    | bicchiere                                 | glass
hyponym     | bar stool                                 | stool
description | a seat with no back                       | stool
misspelling | stoool                                    | stool
loanword    | taburete                                  | stool
synonym     | sofa                                      | couch
synonym     | settee                                    | couch
hyponym     | loveseat                                  | couch
loanword    | sofà                                      | couch
synonym     | throw pillow                              | pillow
synonym     | cushion                                   | pillow
loanword    | cuscino                                   | pillow
synonym     | carpet                                    | rug
regional    | durrie                                    | rug
hyponym     | kilim                                     | rug
loanword    | alfombra                                  | rug
regional    | center table                              | coffee table
description | the low table in front of the couch       | coffee table
loanword    | salontafel                                | coffee table
synonym     | remote                                    | remote control
regional    | clicker                                   | remote control
regional    | zapper                                    | remote control
loanword    | télécommande                              | remote control
hyponym     | tea light                                 | candle
modifier    | the scented candle on the coffee table    | candle
loanword    | mombatti                                  | candle
synonym     | TV unit                                   | tv stand
modifier    | the cabinet under the television          | tv stand
loanword    | porta tv                                  | tv stand
synonym     | TV                                        | television set
regional    | telly                                     | television set
hyponym     | smart TV                                  | television set
loanword    | televisore                                | television set
synonym     | easy chair                                | armchair
hyponym     | recliner                                  | armchair
loanword    | sillón                                    | armchair
synonym     | end table                                 | side table
modifier    | the little table beside the armchair      | side table
loanword    | Beistelltisch                             | side table
hyponym     | floor lamp                                | lamp
loanword    | lampadaire                                | lamp
synonym     | houseplant                                | potted plant
hyponym     | peace lily                                | potted plant
loanword    | hachiue                                   | potted plant
synonym     | bookcase                                  | bookshelf
loanword    | librería                                  | bookshelf
regional    | drapes                                    | curtain
modifier    | the curtains over the window              | curtain
loanword    | parda                                     | curtain
synonym     | painting                                  | picture
hyponym     | framed print                              | picture
loanword    | cuadro                                    | picture
regional    | rubbish bin                               | trash can
regional    | garbage can                               | trash can
brand       | simplehuman bin                           | trash can
loanword    | prullenbak                                | trash can
hyponym     | wall clock                                | clock
misspelling | clokc                                     | clock
loanword    | horloge                                   | clock
description | where I boil water for tea                | kettle
description | the roll you tear sheets off to wipe spills | paper towel
misspelling | trash cna                                 | trash can
modifier    | the clock above the stove                 | clock
modifier    | the glass of water by the sink            | glass
""",
    "openoffice": """
synonym     | work desk                                 | desk
hyponym     | standing desk                             | desk
modifier    | the desk by the window with two monitors  | desk
loanword    | secretária                                | desk
synonym     | external display                          | computer monitor
brand       | LG UltraFine                              | computer monitor
modifier    | the 27-inch monitor on my desk            | computer monitor
misspelling | computer moniter                          | computer monitor
loanword    | moniteur                                  | computer monitor
hyponym     | mechanical keyboard                       | keyboard
brand       | Magic Keyboard                            | keyboard
misspelling | keybaord                                  | keyboard
loanword    | teclado                                   | keyboard
synonym     | mouse                                     | computer mouse
hyponym     | wireless mouse                            | computer mouse
brand       | Logitech MX Master                        | computer mouse
description | the thing I click with                    | computer mouse
loanword    | souris                                    | computer mouse
synonym     | desk chair                                | office chair
synonym     | swivel chair                              | office chair
hyponym     | ergonomic task chair                      | office chair
loanword    | sedia da ufficio                          | office chair
synonym     | coffee cup                                | mug
modifier    | my mug of tea                             | mug
loanword    | tazza                                     | mug
regional    | mobile phone                              | cell phone
brand       | Pixel phone                               | cell phone
hypernym    | phone                                     | cell phone
loanword    | keitai                                    | cell phone
regional    | stapling machine                          | stapler
brand       | Swingline                                 | stapler
misspelling | stapeler                                  | stapler
loanword    | agrafeuse                                 | stapler
hypernym    | lamp                                      | desk lamp
regional    | anglepoise                                | desk lamp
synonym     | task light                                | desk lamp
loanword    | bureaulamp                                | desk lamp
modifier    | the water bottle on the desk              | bottle
modifier    | the plastic bottle                        | bottle
loanword    | bouteille                                 | bottle
regional    | file cabinet                              | filing cabinet
synonym     | filing drawers                            | filing cabinet
modifier    | the metal cabinet with the files          | filing cabinet
variant     | filing-cabinet                            | filing cabinet
loanword    | archivador                                | filing cabinet
synonym     | bookcase                                  | bookshelf
modifier    | the shelves full of binders               | bookshelf
loanword    | estante                                   | bookshelf
modifier    | the tall cabinet with doors               | cabinet
hyponym     | display cabinet                           | cabinet
loanword    | vitrinekast                               | cabinet
hyponym     | laser printer                             | printer
brand       | Epson EcoTank                             | printer
description | the machine that prints                   | printer
loanword    | stampante                                 | printer
synonym     | marker board                              | whiteboard
variant     | white board                               | whiteboard
loanword    | lavagna bianca                            | whiteboard
synonym     | water dispenser                           | water cooler
description | the machine with the big jug of water     | water cooler
misspelling | water cooller                             | water cooler
loanword    | bebedouro                                 | water cooler
synonym     | sofa                                      | couch
regional    | lounge                                    | couch
loanword    | divano                                    | couch
synonym     | area rug                                  | rug
modifier    | the rug under the coffee table            | rug
loanword    | Teppich                                   | rug
hypernym    | low table                                 | coffee table
modifier    | the coffee table in front of the couch    | coffee table
loanword    | table basse                               | coffee table
synonym     | glossy                                    | magazine
brand       | The Economist                             | magazine
variant     | magazines                                 | magazine
loanword    | revista                                   | magazine
synonym     | office plant                              | potted plant
hyponym     | succulent                                 | potted plant
loanword    | kamerplant                                | potted plant
synonym     | wastebasket                               | trash can
regional    | waste-paper basket                        | trash can
loanword    | Papierkorb                                | trash can
synonym     | meeting table                             | conference table
regional    | boardroom table                           | conference table
description | the big table where we hold meetings      | conference table
loanword    | mesa de reuniones                         | conference table
hyponym     | stacking chair                            | chair
synonym     | guest chair                               | chair
loanword    | Stuhl                                     | chair
synonym     | notebook computer                         | laptop
brand       | MacBook Air                               | laptop
misspelling | laptpo                                    | laptop
loanword    | nooto pasokon                             | laptop
synonym     | notepad                                   | notebook
regional    | jotter                                    | notebook
brand       | Moleskine                                 | notebook
loanword    | cuaderno                                  | notebook
synonym     | coat stand                                | coat rack
synonym     | hat stand                                 | coat rack
description | where we hang our jackets                 | coat rack
loanword    | perchero                                  | coat rack
regional    | drapes                                    | curtain
loanword    | gordijn                                   | curtain
hyponym     | wall clock                                | clock
loanword    | tokei                                     | clock
synonym     | rucksack                                  | backpack
brand       | Herschel backpack                         | backpack
loanword    | zaino                                     | backpack
description | the thing that joins sheets of paper together | stapler
description | the big screen my laptop plugs into       | computer monitor
misspelling | whitebaord                                | whiteboard
modifier    | the black keyboard in front of the monitor | keyboard
modifier    | the red stapler on the desk               | stapler
""",
    "apartment": """
hyponym     | single bed                                | bed
hyponym     | bunk bed                                  | bed
loanword    | bistar                                    | bed
synonym     | bed pillow                                | pillow
loanword    | almohada                                  | pillow
synonym     | bedside table                             | nightstand
misspelling | night-stnad                               | nightstand
loanword    | Nachttisch                                | nightstand
hyponym     | bedside lamp                              | lamp
modifier    | the lamp on the nightstand                | lamp
loanword    | lámpara                                   | lamp
hypernym    | clock                                     | alarm clock
hyponym     | clock radio                               | alarm clock
description | the thing that wakes me up                | alarm clock
loanword    | mezamashi dokei                           | alarm clock
hyponym     | novel                                     | book
regional    | hardback                                  | book
modifier    | the book on the nightstand                | book
loanword    | libro                                     | book
synonym     | glasses                                   | eyeglasses
synonym     | spectacles                                | eyeglasses
regional    | specs                                     | eyeglasses
hyponym     | reading glasses                           | eyeglasses
misspelling | eyeglases                                 | eyeglasses
variant     | eye glasses                               | eyeglasses
loanword    | megane                                    | eyeglasses
synonym     | closet                                    | wardrobe
regional    | clothes cupboard                          | wardrobe
misspelling | wardorbe                                  | wardrobe
loanword    | armadio                                   | wardrobe
synonym     | chest of drawers                          | dresser
regional    | tallboy                                   | dresser
brand       | IKEA Hemnes                               | dresser
loanword    | cassettiera                               | dresser
synonym     | TV                                        | television set
synonym     | flat-screen                               | television set
regional    | idiot box                                 | television set
brand       | Samsung QLED                              | television set
loanword    | televisão                                 | television set
synonym     | TV remote                                 | remote control
regional    | doofer                                    | remote control
variant     | remote-control                            | remote control
loanword    | mando a distancia                         | remote control
synonym     | looking glass                             | mirror
hyponym     | wall mirror                               | mirror
loanword    | espejo                                    | mirror
synonym     | carpet                                    | rug
hyponym     | Persian rug                               | rug
loanword    | tapis                                     | rug
regional    | hamper                                    | laundry basket
regional    | linen basket                              | laundry basket
loanword    | wasmand                                   | laundry basket
hyponym     | sneaker                                   | shoe
regional    | trainers                                  | shoe
regional    | runners                                   | shoe
hypernym    | footwear                                  | shoe
brand       | Converse                                  | shoe
variant     | shoes                                     | shoe
loanword    | kutsu                                     | shoe
regional    | towel rail                                | towel rack
regional    | towel bar                                 | towel rack
synonym     | towel holder                              | towel rack
description | the bar the bath towels hang on           | towel rack
loanword    | toallero                                  | towel rack
hyponym     | bath towel                                | towel
hyponym     | bath sheet                                | towel
misspelling | towl                                      | towel
loanword    | taoru                                     | towel
regional    | drapes                                    | curtain
hyponym     | blackout curtain                          | curtain
loanword    | cortina                                   | curtain
synonym     | fridge                                    | refrigerator
brand       | Sub-Zero                                  | refrigerator
misspelling | refrigirator                              | refrigerator
loanword    | frigorífico                               | refrigerator
modifier    | the cupboard under the sink counter       | kitchen cabinet
loanword    | keukenkast                                | kitchen cabinet
regional    | worktop                                   | countertop
synonym     | kitchen counter                           | countertop
loanword    | bancada                                   | countertop
synonym     | microwave oven                            | microwave
misspelling | mircowave                                 | microwave
loanword    | micro-ondes                               | microwave
hyponym     | two-slice toaster                         | toaster
loanword    | torradeira                                | toaster
hyponym     | electric kettle                           | kettle
brand       | Russell Hobbs kettle                      | kettle
loanword    | hervidor                                  | kettle
synonym     | coffee mug                                | mug
loanword    | taza                                      | mug
regional    | chopping board                            | cutting board
hyponym     | breadboard                                | cutting board
description | the board I chop vegetables on            | cutting board
loanword    | planche à découper                        | cutting board
synonym     | upper cabinet                             | wall cabinet
modifier    | the cupboard above the toaster            | wall cabinet
hyponym     | dining table                              | table
hyponym     | kitchen table                             | table
loanword    | mesa                                      | table
hyponym     | dining chair                              | chair
loanword    | cadeira                                   | chair
hyponym     | soup bowl                                 | bowl
loanword    | tigela                                    | bowl
hyponym     | Pink Lady                                 | apple
loanword    | seb                                       | apple
hyponym     | water bottle                              | bottle
loanword    | garrafa                                   | bottle
synonym     | easy chair                                | armchair
hyponym     | recliner                                  | armchair
loanword    | poltrona                                  | armchair
synonym     | end table                                 | side table
loanword    | bijzettafel                               | side table
synonym     | houseplant                                | potted plant
hyponym     | spider plant                              | potted plant
loanword    | planta en maceta                          | potted plant
synonym     | bookcase                                  | bookshelf
loanword    | hondana                                   | bookshelf
synonym     | rucksack                                  | backpack
regional    | knapsack                                  | backpack
loanword    | mochila                                   | backpack
description | the thing I look at myself in             | mirror
description | where the dirty clothes go                | laundry basket
misspelling | cuting board                              | cutting board
modifier    | the shoes by the front door               | shoe
modifier    | the towel on the towel rack               | towel
modifier    | the pair of glasses on the nightstand     | eyeglasses
""",
    "coco": """
hyponym     | pedestrian                                | person
synonym     | human                                     | person
loanword    | Mensch                                    | person
regional    | push bike                                 | bicycle
regional    | cycle                                     | bicycle
hyponym     | BMX                                       | bicycle
loanword    | fiets                                     | bicycle
synonym     | automobile                                | car
regional    | saloon car                                | car
brand       | Toyota Corolla                            | car
loanword    | kuruma                                    | car
synonym     | motorbike                                 | motorcycle
brand       | Harley-Davidson                           | motorcycle
misspelling | motorcyle                                 | motorcycle
loanword    | Motorrad                                  | motorcycle
regional    | aeroplane                                 | airplane
hyponym     | airliner                                  | airplane
brand       | Boeing 747                                | airplane
loanword    | hikouki                                   | airplane
regional    | coach                                     | bus
hyponym     | double-decker                             | bus
loanword    | ônibus                                    | bus
hyponym     | locomotive                                | train
modifier    | the train at the platform                 | train
loanword    | densha                                    | train
regional    | lorry                                     | truck
hyponym     | eighteen-wheeler                          | truck
loanword    | camión                                    | truck
hyponym     | sailboat                                  | boat
hyponym     | canoe                                     | boat
loanword    | barco                                     | boat
synonym     | traffic signal                            | traffic light
regional    | stoplight                                 | traffic light
regional    | robot                                     | traffic light
loanword    | Ampel                                     | traffic light
synonym     | hydrant                                   | fire hydrant
regional    | fireplug                                  | fire hydrant
loanword    | idrante                                   | fire hydrant
description | the red octagonal sign                    | stop sign
variant     | STOP sign                                 | stop sign
loanword    | Stoppschild                               | stop sign
hypernym    | meter                                     | parking meter
description | the post you pay for parking at           | parking meter
loanword    | parquímetro                               | parking meter
hyponym     | park bench                                | bench
loanword    | panchina                                  | bench
hyponym     | pigeon                                    | bird
hyponym     | seagull                                   | bird
loanword    | chidiya                                   | bird
synonym     | kitty                                     | cat
regional    | moggy                                     | cat
hyponym     | tabby                                     | cat
loanword    | neko                                      | cat
synonym     | pooch                                     | dog
hyponym     | labrador                                  | dog
loanword    | kutta                                     | dog
hyponym     | pony                                      | horse
hyponym     | stallion                                  | horse
loanword    | cheval                                    | horse
hyponym     | lamb                                      | sheep
hyponym     | ewe                                       | sheep
loanword    | hitsuji                                   | sheep
hypernym    | cattle                                    | cow
hyponym     | calf                                      | cow
loanword    | vache                                     | cow
synonym     | pachyderm                                 | elephant
misspelling | elephent                                  | elephant
loanword    | haathi                                    | elephant
hyponym     | grizzly                                   | bear
hyponym     | brown bear                                | bear
loanword    | oso                                       | bear
description | the striped horse-like animal             | zebra
variant     | zebras                                    | zebra
loanword    | shimauma                                  | zebra
misspelling | girafe                                    | giraffe
variant     | giraffes                                  | giraffe
loanword    | kirin                                     | giraffe
synonym     | knapsack                                  | backpack
synonym     | rucksack                                  | backpack
regional    | brolly                                    | umbrella
hyponym     | parasol                                   | umbrella
loanword    | paraguas                                  | umbrella
regional    | purse                                     | handbag
brand       | Louis Vuitton bag                         | handbag
loanword    | Handtasche                                | handbag
synonym     | necktie                                   | tie
hyponym     | bow tie                                   | tie
loanword    | corbata                                   | tie
regional    | trolley bag                               | suitcase
synonym     | luggage                                   | suitcase
brand       | Samsonite                                 | suitcase
loanword    | valigia                                   | suitcase
synonym     | flying disc                               | frisbee
brand       | Wham-O                                    | frisbee
loanword    | disco volador                             | frisbee
variant     | ski                                       | skis
modifier    | a pair of alpine skis                     | skis
loanword    | esquís                                    | skis
brand       | Burton board                              | snowboard
variant     | snow board                                | snowboard
loanword    | planche à neige                           | snowboard
hyponym     | soccer ball                               | sports ball
hyponym     | basketball                                | sports ball
hypernym    | ball                                      | sports ball
loanword    | ballon                                    | sports ball
misspelling | kyte                                      | kite
loanword    | cerf-volant                               | kite
hypernym    | bat                                       | baseball bat
brand       | Louisville Slugger                        | baseball bat
loanword    | Baseballschläger                          | baseball bat
synonym     | baseball mitt                             | baseball glove
hyponym     | catcher's mitt                            | baseball glove
loanword    | guante de béisbol                         | baseball glove
variant     | skate board                               | skateboard
misspelling | skatebaord                                | skateboard
loanword    | patineta                                  | skateboard
variant     | surf board                                | surfboard
description | the board you ride waves on               | surfboard
loanword    | prancha de surf                           | surfboard
variant     | tennis racquet                            | tennis racket
brand       | Babolat                                   | tennis racket
loanword    | racchetta                                 | tennis racket
hyponym     | beer bottle                               | bottle
loanword    | bottiglia                                 | bottle
hyponym     | champagne flute                           | wine glass
synonym     | goblet                                    | wine glass
loanword    | copa de vino                              | wine glass
hyponym     | teacup                                    | cup
synonym     | mug                                       | cup
loanword    | xícara                                    | cup
misspelling | frok                                      | fork
loanword    | forchetta                                 | fork
hyponym     | steak knife                               | knife
misspelling | knive                                     | knife
loanword    | cuchillo                                  | knife
hyponym     | teaspoon                                  | spoon
loanword    | chammach                                  | spoon
hyponym     | mixing bowl                               | bowl
loanword    | Schüssel                                  | bowl
brand       | Chiquita                                  | banana
misspelling | bananna                                   | banana
loanword    | kela                                      | banana
hyponym     | Granny Smith                              | apple
loanword    | pomme                                     | apple
regional    | sarnie                                    | sandwich
regional    | hoagie                                    | sandwich
hyponym     | BLT                                       | sandwich
loanword    | tramezzino                                | sandwich
hyponym     | navel orange                              | orange
loanword    | naranja                                   | orange
regional    | calabrese                                 | broccoli
misspelling | brocolli                                  | broccoli
loanword    | brócolis                                  | broccoli
misspelling | carot                                     | carrot
loanword    | zanahoria                                 | carrot
synonym     | frankfurter                               | hot dog
regional    | wiener                                    | hot dog
variant     | hotdog                                    | hot dog
loanword    | perrito caliente                          | hot dog
hyponym     | margherita                                | pizza
brand       | Domino's                                  | pizza
misspelling | piza                                      | pizza
variant     | doughnut                                  | donut
brand       | Krispy Kreme                              | donut
loanword    | ciambella                                 | donut
hyponym     | birthday cake                             | cake
loanword    | gâteau                                    | cake
hyponym     | dining chair                              | chair
loanword    | isu                                       | chair
synonym     | sofa                                      | couch
synonym     | settee                                    | couch
loanword    | canapé                                    | couch
regional    | pot plant                                 | potted plant
synonym     | houseplant                                | potted plant
loanword    | pianta in vaso                            | potted plant
hyponym     | double bed                                | bed
loanword    | letto                                     | bed
synonym     | dinner table                              | dining table
hypernym    | table                                     | dining table
loanword    | mesa de jantar                            | dining table
regional    | loo                                       | toilet
regional    | dunny                                     | toilet
synonym     | lavatory                                  | toilet
loanword    | inodoro                                   | toilet
synonym     | television                                | tv
regional    | telly                                     | tv
brand       | Samsung Smart TV                          | tv
loanword    | télé                                      | tv
synonym     | notebook computer                         | laptop
brand       | Chromebook                                | laptop
loanword    | portátil                                  | laptop
synonym     | computer mouse                            | mouse
brand       | Logitech mouse                            | mouse
loanword    | ratón                                     | mouse
synonym     | remote control                            | remote
regional    | clicker                                   | remote
loanword    | telecomando                               | remote
hyponym     | computer keyboard                         | keyboard
loanword    | tastiera                                  | keyboard
regional    | mobile phone                              | cell phone
brand       | Samsung Galaxy                            | cell phone
loanword    | móvil                                     | cell phone
synonym     | microwave oven                            | microwave
loanword    | microondas                                | microwave
regional    | cooker                                    | oven
loanword    | horno                                     | oven
hyponym     | pop-up toaster                            | toaster
loanword    | tostapane                                 | toaster
synonym     | washbasin                                 | sink
loanword    | lavabo                                    | sink
synonym     | fridge                                    | refrigerator
loanword    | Kühlschrank                               | refrigerator
hyponym     | paperback                                 | book
loanword    | Buch                                      | book
hyponym     | alarm clock                               | clock
loanword    | relógio                                   | clock
synonym     | flower vase                               | vase
loanword    | florero                                   | vase
synonym     | pair of scissors                          | scissors
synonym     | shears                                    | scissors
loanword    | hasami                                    | scissors
synonym     | teddy                                     | teddy bear
synonym     | stuffed bear                              | teddy bear
loanword    | ours en peluche                           | teddy bear
variant     | hair dryer                                | hair drier
synonym     | blow-dryer                                | hair drier
brand       | Dyson Supersonic                          | hair drier
loanword    | Föhn                                      | hair drier
hyponym     | electric toothbrush                       | toothbrush
brand       | Oral-B                                    | toothbrush
loanword    | cepillo de dientes                        | toothbrush
description | the animal that says moo                  | cow
description | a tall spotted animal with a long neck    | giraffe
description | the thing you cut paper with              | scissors
description | the machine that reheats leftovers        | microwave
description | a long seat in the park                   | bench
description | the thing firefighters attach hoses to    | fire hydrant
description | the big grey animal with a trunk          | elephant
description | a sausage in a bun                        | hot dog
description | the thing that tells the time on the wall | clock
modifier    | the yellow school bus                     | bus
modifier    | the pickup truck in the driveway          | truck
modifier    | the black cat on the windowsill           | cat
modifier    | the dog sleeping on the couch             | dog
modifier    | the laptop on the dining table            | laptop
modifier    | the striped umbrella on the beach         | umbrella
modifier    | a brown leather handbag                   | handbag
modifier    | the school backpack on the chair          | backpack
modifier    | a slice of pepperoni pizza                | pizza
hypernym    | aircraft                                  | airplane
hypernym    | citrus fruit                              | orange
hypernym    | feline                                    | cat
hypernym    | canine                                    | dog
hypernym    | neckwear                                  | tie
hypernym    | watercraft                                | boat
hypernym    | timepiece                                 | clock
misspelling | bycicle                                   | bicycle
misspelling | umbrela                                   | umbrella
misspelling | sandwhich                                 | sandwich
misspelling | scisors                                   | scissors
misspelling | toothbrsuh                                | toothbrush
misspelling | hydrent                                   | fire hydrant
misspelling | tedy bear                                 | teddy bear
misspelling | trafic light                              | traffic light
misspelling | keybord                                   | keyboard
variant     | Teddy-Bear                                | teddy bear
variant     | t.v.                                      | tv
variant     | hairdryer                                 | hair drier
variant     | wine-glass                                | wine glass
variant     | tooth brush                               | toothbrush
variant     | Bicycles                                  | bicycle
""",
}

# kind | query
_PROBES: dict[str, str] = {
    "office": """
shares-word | desk fan
shares-word | chair mat
shares-word | headache tablet
shares-word | bottle opener
shares-word | water cooler
shares-word | table tennis paddle
shares-word | lamp post
shares-word | cabinet key
near        | laptop
near        | scanner
near        | fax machine
near        | stool
near        | corkboard
near        | blackboard
near        | briefcase
near        | projector
near        | smartphone
near        | paper shredder
near        | coat stand
near        | coffee mug
other       | fire extinguisher
other       | microwave
other       | umbrella
other       | guitar
other       | stapler
other       | coffee machine
other       | vacuum cleaner
other       | bicycle
""",
    "living": """
shares-word | coffee maker
shares-word | coffee mug
shares-word | guitar case
shares-word | guitar amp
shares-word | tv remote
shares-word | bookshelf speaker
shares-word | table football
shares-word | picture book
near        | banjo
near        | violin
near        | footstool
near        | beanbag
near        | soundbar
near        | projector screen
near        | magazine rack
near        | mirror
near        | photo album
near        | fruit bowl
near        | throw blanket
near        | piano
other       | fireplace
other       | wall clock
other       | ceiling fan
other       | radiator
other       | cat
other       | bicycle
other       | rug
other       | candle
""",
    "bedroom": """
shares-word | water heater
shares-word | laptop stand
shares-word | desk fan
shares-word | disco mirror ball
shares-word | sports shoes
shares-word | water pistol
shares-word | laundry detergent
shares-word | bed bug spray
near        | hammock
near        | chest of drawers
near        | tablet
near        | desktop computer
near        | suitcase
near        | handbag
near        | stool
near        | blanket
near        | clothes rack
near        | coffee mug
other       | teddy bear
other       | rug
other       | curtain
other       | ceiling fan
other       | radiator
other       | alarm clock
other       | television
other       | guitar
other       | vacuum cleaner
other       | ironing board
""",
    "kitchen": """
shares-word | towel rail
shares-word | mug tree
shares-word | bottle opener
shares-word | glass jar
shares-word | coffee grinder
shares-word | coffee machine
shares-word | candle holder
shares-word | phone charger
shares-word | trash compactor
shares-word | paper plate
shares-word | book stand
near        | dishwasher
near        | chest freezer
near        | teapot
near        | saucepan
near        | plate
near        | pear
near        | tablet
near        | landline phone
near        | magazine
near        | paper napkin
near        | oven mitt
near        | bench
near        | bean bag
near        | doormat
near        | blinds
near        | mirror
near        | wristwatch
near        | incense stick
other       | ironing board
other       | vacuum cleaner
other       | fire extinguisher
other       | broom
other       | piano
other       | umbrella
""",
    "openoffice": """
shares-word | desk fan
shares-word | mouse trap
shares-word | mouse pad
shares-word | phone booth
shares-word | coat hanger
shares-word | magazine rack
shares-word | chair mat
shares-word | water heater
shares-word | laptop stand
shares-word | coffee machine
shares-word | desk phone
near        | projector
near        | scanner
near        | paper shredder
near        | corkboard
near        | flip chart
near        | tablet
near        | hole punch
near        | tape dispenser
near        | ring binder
near        | newspaper
near        | umbrella stand
near        | vending machine
near        | bench
near        | stool
near        | blinds
near        | safe
near        | wristwatch
near        | briefcase
near        | calculator
other       | fire extinguisher
other       | microwave
other       | guitar
other       | bicycle
other       | dartboard
other       | fish tank
""",
    "apartment": """
shares-word | smoke alarm
shares-word | shoe rack
shares-word | shoe horn
shares-word | table tennis bat
shares-word | Apple Watch
shares-word | bottle opener
shares-word | lamp post
shares-word | kitchen scale
shares-word | shower curtain
shares-word | mirror ball
near        | sofa
near        | hammock
near        | chest freezer
near        | dishwasher
near        | stove
near        | sunglasses
near        | contact lenses
near        | sock
near        | magazine
near        | e-reader
near        | coat rack
near        | bath mat
near        | blanket
near        | blinds
near        | teapot
near        | plate
near        | pear
near        | drinking glass
near        | stool
near        | suitcase
near        | handbag
near        | clothes hanger
other       | painting
other       | bathtub
other       | toilet
other       | vacuum cleaner
other       | guitar
other       | iron
""",
    "coco": """
shares-word | oven glove
shares-word | pancake
shares-word | cupboard
shares-word | bus stop
shares-word | car seat
shares-word | bird cage
shares-word | bookshelf
shares-word | toilet paper
shares-word | knife block
shares-word | ski poles
shares-word | fire extinguisher
shares-word | pizza cutter
shares-word | wine rack
shares-word | tennis shoe
shares-word | baseball cap
shares-word | rocking horse
shares-word | zebra crossing
shares-word | bench press
shares-word | traffic cone
shares-word | apple pie
shares-word | toilet brush
shares-word | mouse trap
shares-word | mouse pad
shares-word | scissor lift
near        | helicopter
near        | tractor
near        | donkey
near        | goat
near        | chopsticks
near        | ladle
near        | spatula
near        | tablet
near        | stool
near        | bathtub
near        | razor
near        | comb
near        | hairbrush
near        | hair straightener
near        | doll
near        | lemon
near        | cauliflower
near        | wallet
near        | wristwatch
near        | teapot
other       | wheelchair
other       | piano
other       | lion
other       | monkey
other       | rabbit
other       | shopping cart
other       | stroller
other       | mailbox
other       | hammer
other       | violin
other       | hockey stick
other       | sunglasses
other       | watermelon
other       | pineapple
other       | sushi
other       | croissant
other       | washing machine
other       | blender
""",
}


def blind_pairs() -> list[BlindPair]:
    """Every (scene, query, intended class, kind), in file order."""
    return pairs_from(_PAIRS)


def blind_probes() -> list[BlindProbe]:
    """Every absent-object probe (scene, query, kind): no class of that scene is what the query names."""
    return probes_from(_PROBES)


def half_of(scene: str, query: str) -> str:
    """'blind6-A' or 'blind6-B', by the parity of sha1("round7|scene|query")'s first byte: fixed before any result."""
    return hashed_half(scene, query, salt="round7", halves=("blind6-A", "blind6-B"))
