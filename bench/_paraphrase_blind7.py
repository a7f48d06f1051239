"""The BLIND held-back paraphrase set of round 8 (issue 16): (scene, query, intended class) pairs and absent probes.

Written by hand, in one sitting, as users of a home/office robot would type them, by an engineer (a helper session)
who saw neither the matcher (mapper/vocab), its vocabulary program (scripts/make_vocab.py), bench/RESULTS.md, nor the
tables of the earlier sets (bench/_paraphrase_pairs.py, bench/_paraphrase_fresh.py and the blind sets of rounds 3 to
7); only the interface of bench/_paraphrase_blind.py (its header and its helper functions) and the scene labels were
shown, and a checker that named which of this file's own queries an earlier set already asks (most were replaced).
Committed before anything was run against it: neither the benchmark nor the matcher has seen it.

781 pairs and 308 probes over seven scenes: the simulator's office, living and bedroom (50-51 pairs, 26 probes
each), the larger kitchen (134 / 50), openoffice (104 / 46) and apartment (126 / 46) rooms, and "coco" (265 / 88),
where all 80 COCO classes are present; every label is asked at least twice. Pair kinds: description (20%: what it is,
does or where it is, as phrases, relative clauses and requests), loanword (20%: Spanish, French, German, Italian,
Portuguese, Dutch, Hindi in Latin script, Japanese in romaji, with and without articles), modifier (12%: colour,
material, size, place, owner, nearby objects), synonym (12%), hyponym (8%), regional (7%: British, American, Irish,
Indian, Australian / New Zealand, Canadian, South African, Kenyan English), brand (6%), misspelling (6%), hypernym (5%)
and variant (4%: plural, case, hyphen, spacing); a few are whole-sentence requests, labelled by their object word.
Probes: near (40%: a neighbour of a present class that is not it), shares-word (30%: contains a present class's word
but names something else) and other (30%: plainly absent things, descriptions of absent things, sentence requests).
37 pairs (5%) and no probe are asked by an earlier set as well.

Halves: `half_of(scene, query)` is fixed by a hash salted "round8", never by an outcome; both halves ("blind7-A" and
"blind7-B") are held back, the split only lets a later round tune on one of them if it must.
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
description | the piece of furniture with drawers I work at  | desk
description | somewhere to sit while I type                  | office chair
description | the board you write on with dry markers        | whiteboard
description | the shelves where all the reference books are  | bookshelf
description | the bag I carry on my back to work             | backpack
description | something I can refill with water and sip from | water bottle
description | the screen plugged into my computer            | desktop monitor
description | the machine that puts documents on paper       | printer
description | where I toss scrap paper and wrappers          | trash bin
description | the touchscreen gadget without a keyboard      | tablet
modifier    | the tall grey cabinet by the door              | cabinet
modifier    | my black mesh chair with wheels                | office chair
modifier    | the monitor on the left                        | desktop monitor
modifier    | my steel water bottle on the windowsill        | water bottle
modifier    | the little plant next to the window            | plant
modifier    | the round table by the window                  | table
synonym     | computer desk                                  | desk
synonym     | garbage pail                                   | trash bin
synonym     | external monitor                               | desktop monitor
synonym     | desk light                                     | lamp
synonym     | task lamp                                      | lamp
synonym     | supply cabinet                                 | cabinet
hypernym    | bag                                            | backpack
hypernym    | seating                                        | office chair
hypernym    | vegetation                                     | plant
hyponym     | Android tablet                                 | tablet
hyponym     | rubber plant                                   | plant
hyponym     | gooseneck lamp                                 | lamp
hyponym     | corner desk                                    | desk
regional    | please fetch my rucksack                       | backpack
regional    | my tab                                         | tablet
regional    | waste-paper bin                                | trash bin
regional    | steel almirah                                  | cabinet
brand       | Surface Pro                                    | tablet
brand       | Epson EcoTank                                  | printer
brand       | CamelBak                                       | water bottle
misspelling | backpakc                                       | backpack
misspelling | offfice chair                                  | office chair
misspelling | wihteboard                                     | whiteboard
variant     | book shelf                                     | bookshelf
variant     | desk top monitor                               | desktop monitor
loanword    | la impresora                                   | printer
loanword    | Pflanze                                        | plant
loanword    | Schrank                                        | cabinet
loanword    | howaitoboodo                                   | whiteboard
loanword    | lampe de bureau                                | lamp
loanword    | le bureau                                      | desk
loanword    | scaffale                                       | bookshelf
loanword    | gourde                                         | water bottle
loanword    | cestino                                        | trash bin
loanword    | Tisch                                          | table
""",
    "living": """
description | the long padded seat for three people       | sofa
description | the soft square thing you hug on the sofa   | cushion
description | the furniture the television sits on        | tv stand
description | what we watch the football on               | tv
description | a comfy seat just for one person, with arms | armchair
description | what I put fresh-cut flowers in             | vase
description | the framed thing hanging on the wall        | picture
description | the shelves full of novels                  | bookshelf
description | something to light up the reading corner    | lamp
description | the leafy thing growing in a pot            | plant
modifier    | the grey velvet sofa                        | sofa
modifier    | the tasselled cushion on the armchair       | cushion
modifier    | the glass-top coffee table                  | coffee table
modifier    | my dad's old guitar                         | guitar
modifier    | the blue ceramic vase on the shelf          | vase
modifier    | the framed photo above the sofa             | picture
synonym     | television                                  | tv
synonym     | end table                                   | side table
synonym     | the artwork on the wall                     | picture
synonym     | my axe                                      | guitar
synonym     | accent table                                | side table
synonym     | framed poster                               | picture
hypernym    | lighting                                    | lamp
hypernym    | vegetation                                  | plant
hyponym     | wingback chair                              | armchair
hyponym     | classical guitar                            | guitar
hyponym     | club chair                                  | armchair
hyponym     | portrait                                    | picture
regional    | the telly                                   | tv
regional    | the goggle box                              | tv
regional    | nest of tables                              | side table
regional    | uplighter                                   | lamp
brand       | La-Z-Boy                                    | armchair
brand       | IKEA Ektorp                                 | sofa
brand       | Noguchi table                               | coffee table
misspelling | televsion                                   | tv
misspelling | vace                                        | vase
misspelling | picure                                      | picture
variant     | TV-stand                                    | tv stand
variant     | tv stands                                   | tv stand
loanword    | le coussin                                  | cushion
loanword    | takiya                                      | cushion
loanword    | bankstel                                    | sofa
loanword    | almofada                                    | cushion
loanword    | vaas                                        | vase
loanword    | Zimmerpflanze                               | plant
loanword    | plante verte                                | plant
loanword    | libreria                                    | bookshelf
loanword    | table d'appoint                             | side table
loanword    | TV-Schrank                                  | tv stand
""",
    "bedroom": """
description | the thing I sleep on every night                       | bed
description | the soft thing I rest my head on at night              | pillow
description | the little table beside the bed where my phone charges | nightstand
description | the tall cupboard where my shirts hang                 | wardrobe
description | where I throw my dirty clothes                         | laundry basket
description | the bag I pack my gym kit in                           | sports bag
description | the computer I can fold shut                           | laptop
description | the table where I do my homework                       | desk
description | something to sit on at the desk                        | chair
description | what I carry water in when I go running                | water bottle
modifier    | the unmade double bed                                  | bed
modifier    | my memory foam pillow                                  | pillow
modifier    | the white nightstand on my side                        | nightstand
modifier    | the cactus on the windowsill                           | plant
modifier    | the mirror on the back of the door                     | mirror
modifier    | the potted fern on the sill                            | plant
synonym     | armoire                                                | wardrobe
synonym     | bedside lamp                                           | lamp
synonym     | athletic bag                                           | sports bag
synonym     | workout bag                                            | sports bag
synonym     | reading lamp                                           | lamp
synonym     | wall mirror                                            | mirror
hypernym    | electronic device                                      | laptop
hypernym    | seating                                                | chair
hypernym    | drinkware                                              | water bottle
hyponym     | body pillow                                            | pillow
hyponym     | swivel chair                                           | chair
hyponym     | canopy bed                                             | bed
hyponym     | salt lamp                                              | lamp
regional    | washing basket                                         | laundry basket
regional    | school bag                                             | backpack
regional    | book bag                                               | backpack
regional    | my lappy                                               | laptop
brand       | Nalgene                                                | water bottle
brand       | Herschel                                               | backpack
brand       | S'well                                                 | water bottle
misspelling | piilow                                                 | pillow
misspelling | wardrope                                               | wardrobe
misspelling | laudry basket                                          | laundry basket
variant     | night stand                                            | nightstand
variant     | Water-Bottle                                           | water bottle
loanword    | le lit                                                 | bed
loanword    | el armario                                             | wardrobe
loanword    | garde-robe                                             | wardrobe
loanword    | miroir                                                 | mirror
loanword    | Schreibtisch                                           | desk
loanword    | la silla                                               | chair
loanword    | bolsa de deporte                                       | sports bag
loanword    | panier à linge                                         | laundry basket
loanword    | lámpara de noche                                       | lamp
loanword    | Nachttischlampe                                        | lamp
""",
    "kitchen": """
description | the cold box where the milk is kept                       | refrigerator
description | the cupboards under the counter                           | kitchen cabinet
description | the cabinets mounted up on the wall above the counter     | wall cabinet
description | the work surface running along the wall                   | countertop
description | the freestanding counter in the middle of the room        | kitchen island
description | where I put the pot to cook pasta                         | stove
description | the box that reheats leftovers in a minute                | microwave
description | the little oven on the counter for reheating pizza slices | toaster oven
description | the pop-up thing that makes toast                         | toaster
description | I need something to boil water in                         | kettle
description | something for my coffee, with a handle                    | mug
description | the rack where the plates drip dry                        | dish rack
description | the squishy thing I scrub the pans with                   | sponge
description | something to serve the soup in                            | bowl
description | the piece of fruit on the counter                         | apple
description | the roll of disposable paper for wiping spills            | paper towel
description | something clear to pour juice into                        | glass
description | a tall seat at the breakfast bar                          | stool
description | the big soft seat for three people                        | couch
description | the carpet on the floor by the couch                      | rug
description | the thing you point at the tv to change channels          | remote control
description | the wax thing with a wick                                 | candle
description | the unit the TV is on                                     | tv stand
description | the screen we watch the news on                           | television set
description | the padded single seat with arms                          | armchair
description | the small table beside the armchair                       | side table
description | the fabric hanging over the window                        | curtain
modifier    | the stainless steel fridge                                | refrigerator
modifier    | the white cupboards below the sink                        | kitchen cabinet
modifier    | the glass-front upper cabinets                            | wall cabinet
modifier    | the granite counter next to the stove                     | countertop
modifier    | the marble island                                         | kitchen island
modifier    | the four-burner gas stove                                 | stove
modifier    | the striped tea towel on the handle                       | towel
modifier    | the black microwave above the stove                       | microwave
modifier    | the two-slice toaster                                     | toaster
modifier    | the striped throw pillow on the couch                     | pillow
modifier    | the tall white bookcase                                   | bookshelf
modifier    | the painting above the couch                              | picture
modifier    | the wall clock above the door                             | clock
modifier    | my phone on the counter                                   | cell phone
modifier    | the recipe book on the shelf                              | book
modifier    | the empty water bottle on the counter                     | bottle
synonym     | waste bin                                                 | trash can
synonym     | TV console                                                | tv stand
synonym     | cloth towel                                               | towel
synonym     | tea kettle                                                | kettle
synonym     | tea mug                                                   | mug
synonym     | dish sponge                                               | sponge
synonym     | dish strainer                                             | dish rack
synonym     | cell                                                      | cell phone
synonym     | counter stool                                             | stool
synonym     | accent pillow                                             | pillow
synonym     | channel changer                                           | remote control
synonym     | votive                                                    | candle
synonym     | flat screen                                               | television set
synonym     | accent table                                              | side table
synonym     | indoor plant                                              | potted plant
synonym     | book rack                                                 | bookshelf
hypernym    | reading material                                          | book
hypernym    | greenery                                                  | potted plant
hypernym    | produce                                                   | apple
hypernym    | stemware                                                  | glass
hypernym    | waste receptacle                                          | trash can
hypernym    | flora                                                     | potted plant
hypernym    | lighting                                                  | lamp
hyponym     | french door fridge                                        | refrigerator
hyponym     | sectional                                                 | couch
hyponym     | shag rug                                                  | rug
hyponym     | cuckoo clock                                              | clock
hyponym     | convection toaster oven                                   | toaster oven
hyponym     | runner rug                                                | rug
hyponym     | cafe curtains                                             | curtain
hyponym     | grandfather clock                                         | clock
hyponym     | family photo                                              | picture
hyponym     | ketchup bottle                                            | bottle
hyponym     | milk bottle                                               | bottle
regional    | jug kettle                                                | kettle
regional    | wall cupboard                                             | wall cabinet
regional    | the doofer                                                | remote control
regional    | handphone                                                 | cell phone
regional    | the press under the sink                                  | kitchen cabinet
regional    | range cooker                                              | stove
regional    | centre table                                              | coffee table
regional    | the idiot box                                             | television set
regional    | standard lamp                                             | lamp
brand       | the simplehuman                                           | trash can
brand       | Billy bookcase                                            | bookshelf
brand       | Duralex                                                   | glass
brand       | June oven                                                 | toaster oven
brand       | Brawny                                                    | paper towel
brand       | Plenty                                                    | paper towel
brand       | Diptyque                                                  | candle
brand       | Ektorp                                                    | couch
misspelling | refrigirator                                              | refrigerator
misspelling | spunge                                                    | sponge
misspelling | countertp                                                 | countertop
misspelling | televsion set                                             | television set
misspelling | tosater oven                                              | toaster oven
misspelling | microwae                                                  | microwave
misspelling | sinck                                                     | sink
misspelling | dishrak                                                   | dish rack
variant     | counter-top                                               | countertop
variant     | Dish Rack                                                 | dish rack
variant     | trashcan                                                  | trash can
variant     | T.V. stand                                                | tv stand
variant     | kitchen-island                                            | kitchen island
loanword    | el fregadero                                              | sink
loanword    | el microondas                                             | microwave
loanword    | tostapane                                                 | toaster
loanword    | la taza                                                   | mug
loanword    | ciotola                                                   | bowl
loanword    | Handy                                                     | cell phone
loanword    | essuie-tout                                               | paper towel
loanword    | reloj de pared                                            | clock
loanword    | Herd                                                      | stove
loanword    | torchon                                                   | towel
loanword    | pensile                                                   | wall cabinet
loanword    | Unterschrank                                              | kitchen cabinet
loanword    | cojín                                                     | pillow
loanword    | Sessel                                                    | armchair
loanword    | le tableau                                                | picture
loanword    | mesa auxiliar                                             | side table
loanword    | pia                                                       | sink
loanword    | broodrooster                                              | toaster
loanword    | tazza                                                     | mug
loanword    | mela                                                      | apple
loanword    | Kochbuch                                                  | book
loanword    | tabouret                                                  | stool
loanword    | coussin                                                   | pillow
loanword    | Couchtisch                                                | coffee table
loanword    | Stehlampe                                                 | lamp
loanword    | Bild                                                      | picture
loanword    | Geschirrtuch                                              | towel
""",
    "openoffice": """
description | the screen my computer shows things on        | computer monitor
description | the thing with keys I type on                 | keyboard
description | the thing I click to move the pointer         | computer mouse
description | the rolling chair with adjustable height      | office chair
description | a plain chair for visitors, no wheels         | chair
description | the phone I carry in my pocket                | cell phone
description | the thing that clips papers together          | stapler
description | the little light on my desk                   | desk lamp
description | the metal drawers where the files are kept    | filing cabinet
description | the cupboard with doors for storing supplies  | cabinet
description | what prints out the reports                   | printer
description | the board we draw diagrams on during meetings | whiteboard
description | where I refill my cup with cold water         | water cooler
description | somewhere soft to lie down in the break area  | couch
description | the low table in the lounge corner            | coffee table
description | something glossy to flip through while I wait | magazine
description | the paper pad I jot my notes in               | notebook
description | where I throw away my wrappers                | trash can
description | the portable computer I bring to meetings     | laptop
description | where I hang my jacket when I come in         | coat rack
description | the fabric covering the window                | curtain
modifier    | the standing desk by the window               | desk
modifier    | the left-hand monitor                         | computer monitor
modifier    | the wireless keyboard                         | keyboard
modifier    | my bluetooth mouse                            | computer mouse
modifier    | my grey swivel chair with the lumbar support  | office chair
modifier    | the red stapler                               | stapler
modifier    | the mug with the company logo                 | mug
modifier    | the striped rug in the lounge                 | rug
modifier    | the snake plant by the lifts                  | potted plant
modifier    | the long table in the boardroom               | conference table
modifier    | the big clock above the door                  | clock
modifier    | my black backpack under the desk              | backpack
modifier    | the tall bookshelf in the lounge              | bookshelf
synonym     | storage cupboard                              | cabinet
synonym     | dry-erase board                               | whiteboard
synonym     | waste basket                                  | trash can
synonym     | visitor chair                                 | chair
synonym     | tea mug                                       | mug
synonym     | cell                                          | cell phone
synonym     | desk light                                    | desk lamp
synonym     | shelving unit                                 | bookshelf
synonym     | office water cooler                           | water cooler
synonym     | lounge sofa                                   | couch
synonym     | lounge table                                  | coffee table
synonym     | writing pad                                   | notebook
synonym     | laptop computer                               | laptop
hypernym    | publication                                   | magazine
hypernym    | floor covering                                | rug
hypernym    | greenery                                      | potted plant
hypernym    | vegetation                                    | potted plant
hypernym    | window treatment                              | curtain
hyponym     | L-shaped desk                                 | desk
hyponym     | banker's lamp                                 | desk lamp
hyponym     | lateral filing cabinet                        | filing cabinet
hyponym     | sleeper sofa                                  | couch
hyponym     | legal pad                                     | notebook
hyponym     | vertical file cabinet                         | filing cabinet
hyponym     | multifunction printer                         | printer
hyponym     | digital clock                                 | clock
regional    | my mobile phone                               | cell phone
regional    | dry-wipe board                                | whiteboard
regional    | almirah                                       | cabinet
regional    | printing machine                              | printer
regional    | a glossy                                      | magazine
regional    | waste paper basket                            | trash can
regional    | dhurrie                                       | rug
brand       | Culligan                                      | water cooler
brand       | Fjällräven Kånken                             | backpack
brand       | the Aeron                                     | office chair
brand       | Razer DeathAdder                              | computer mouse
brand       | Nalgene                                       | bottle
brand       | JanSport                                      | backpack
misspelling | staplr                                        | stapler
misspelling | coat rak                                      | coat rack
misspelling | montior                                       | computer monitor
misspelling | bottel                                        | bottle
misspelling | boockshelf                                    | bookshelf
misspelling | conferece table                               | conference table
variant     | Coat Racks                                    | coat rack
variant     | cellphone                                     | cell phone
variant     | lap top                                       | laptop
variant     | Computer-Monitor                              | computer monitor
loanword    | la souris                                     | computer mouse
loanword    | noto pasokon                                  | laptop
loanword    | lavagna                                       | whiteboard
loanword    | papelera                                      | trash can
loanword    | Bürostuhl                                     | office chair
loanword    | Topfpflanze                                   | potted plant
loanword    | armario                                       | cabinet
loanword    | tappeto                                       | rug
loanword    | horloge                                       | clock
loanword    | rideau                                        | curtain
loanword    | kiiboodo                                      | keyboard
loanword    | la taza                                       | mug
loanword    | tasse                                         | mug
loanword    | Hefter                                        | stapler
loanword    | lámpara de escritorio                         | desk lamp
loanword    | bottiglia                                     | bottle
loanword    | Couchtisch                                    | coffee table
loanword    | table de conférence                           | conference table
loanword    | Besprechungstisch                             | conference table
loanword    | cortina                                       | curtain
loanword    | reloj de pared                                | clock
""",
    "apartment": """
description | where I crash at night                           | bed
description | the soft thing under my head when I sleep        | pillow
description | the little table right next to the bed           | nightstand
description | the thing that beeps to wake me up               | alarm clock
description | the things I wear on my nose to read             | eyeglasses
description | something to read before bed                     | book
description | the tall cupboard where my coats hang            | wardrobe
description | the chest with drawers for my socks and t-shirts | dresser
description | the thing we watch movies on                     | television set
description | the thing to turn the tv volume up with          | remote control
description | what I check my hair in before leaving           | mirror
description | the mat on the floor in the living room          | rug
description | where dirty laundry goes                         | laundry basket
description | what I put on my feet to go outside              | shoe
description | the bar on the wall where towels hang            | towel rack
description | something to dry off with after a shower         | towel
description | what covers the window at night                  | curtain
description | where the milk and eggs stay cold                | refrigerator
description | the cupboards below the counter                  | kitchen cabinet
description | the cupboards hung above the counter             | wall cabinet
description | the kitchen work surface next to the fridge      | countertop
description | the thing that reheats my coffee in 30 seconds   | microwave
description | the gadget that browns bread slices              | toaster
description | what I boil water for tea in                     | kettle
description | my cup with a handle for hot drinks              | mug
modifier    | the queen bed with the grey duvet                | bed
modifier    | the fluffy white pillow                          | pillow
modifier    | the nightstand on my side of the bed             | nightstand
modifier    | the brass floor lamp                             | lamp
modifier    | the digital clock on the nightstand              | alarm clock
modifier    | my favourite mug with the chip in it             | mug
modifier    | the big wooden cutting board                     | cutting board
modifier    | the round dining table                           | table
modifier    | the wooden dining chair                          | chair
modifier    | the mixing bowl on the counter                   | bowl
modifier    | the shiny red apple                              | apple
modifier    | the tartan armchair                              | armchair
modifier    | the marble side table                            | side table
modifier    | the big plant in the corner                      | potted plant
modifier    | my old school backpack                           | backpack
modifier    | the glass bottle of olive oil                    | bottle
synonym     | reading lamp                                     | lamp
synonym     | clothes closet                                   | wardrobe
synonym     | icebox                                           | refrigerator
synonym     | base cabinets                                    | kitchen cabinet
synonym     | upper cabinets                                   | wall cabinet
synonym     | drawer chest                                     | dresser
synonym     | flatscreen                                       | television set
synonym     | channel changer                                  | remote control
synonym     | floor rug                                        | rug
synonym     | laundry hamper                                   | laundry basket
synonym     | towel hanger                                     | towel rack
synonym     | drapery                                          | curtain
synonym     | work surface                                     | countertop
synonym     | bread toaster                                    | toaster
synonym     | shelving unit                                    | bookshelf
hypernym    | window covering                                  | curtain
hypernym    | reading material                                 | book
hypernym    | bath linen                                       | towel
hypernym    | produce                                          | apple
hypernym    | literature                                       | book
hypernym    | vegetation                                       | potted plant
hyponym     | king size bed                                    | bed
hyponym     | feather pillow                                   | pillow
hyponym     | vanity mirror                                    | mirror
hyponym     | kilim                                            | rug
hyponym     | loafers                                          | shoe
hyponym     | beach towel                                      | towel
hyponym     | gooseneck kettle                                 | kettle
hyponym     | folding chair                                    | chair
hyponym     | daypack                                          | backpack
hyponym     | wing chair                                       | armchair
regional    | the zapper                                       | remote control
regional    | takkies                                          | shoe
regional    | wall unit                                        | wall cabinet
regional    | take me to the jug so I can make tea             | kettle
regional    | bedside locker                                   | nightstand
regional    | fridge-freezer                                   | refrigerator
regional    | readers                                          | eyeglasses
regional    | cheaters                                         | eyeglasses
regional    | lamp table                                       | side table
brand       | my Warby Parkers                                 | eyeglasses
brand       | JanSport                                         | backpack
brand       | Epicurean                                        | cutting board
brand       | IKEA Poäng                                       | armchair
brand       | IKEA Billy                                       | bookshelf
brand       | Fjällräven                                       | backpack
brand       | Hydro Flask                                      | bottle
misspelling | mirorr                                           | mirror
misspelling | mirrer                                           | mirror
misspelling | laundrey basket                                  | laundry basket
misspelling | microwav                                         | microwave
misspelling | toastor                                          | toaster
misspelling | cuting bord                                      | cutting board
misspelling | bottel                                           | bottle
misspelling | bookshlef                                        | bookshelf
variant     | night-stand                                      | nightstand
variant     | cutting-board                                    | cutting board
variant     | Television Set                                   | television set
variant     | counter top                                      | countertop
variant     | Microwaves                                       | microwave
loanword    | la almohada                                      | pillow
loanword    | tansu                                            | dresser
loanword    | penderie                                         | wardrobe
loanword    | zapatos                                          | shoe
loanword    | rideaux                                          | curtain
loanword    | geladeira                                        | refrigerator
loanword    | tostadora                                        | toaster
loanword    | la mesa                                          | table
loanword    | tavolo                                           | table
loanword    | silla                                            | chair
loanword    | kursi                                            | chair
loanword    | tazón                                            | bowl
loanword    | Apfel                                            | apple
loanword    | Bücherregal                                      | bookshelf
loanword    | lampe de chevet                                  | lamp
loanword    | guarda-roupa                                     | wardrobe
loanword    | comò                                             | dresser
loanword    | portasciugamani                                  | towel rack
loanword    | Tisch                                            | table
loanword    | bol                                              | bowl
loanword    | ciotola                                          | bowl
loanword    | pomme                                            | apple
loanword    | mesita auxiliar                                  | side table
loanword    | Beistelltisch                                    | side table
loanword    | Topfpflanze                                      | potted plant
""",
    "coco": """
description | someone standing by the door                               | person
description | the two-wheeler you pedal                                  | bicycle
description | a bike with an engine                                      | motorcycle
description | the thing that flies people across oceans                  | airplane
description | the big vehicle that carries lots of passengers on a route | bus
description | the thing that runs on railway tracks                      | train
description | something that floats and carries people across the lake   | boat
description | the red amber green light at the junction                  | traffic light
description | the red thing firefighters hook their hoses to             | fire hydrant
description | the red octagon sign                                       | stop sign
description | the coin machine for street parking                        | parking meter
description | the long wooden seat in the park for several people        | bench
description | something with wings and feathers                          | bird
description | the furry pet that meows                                   | cat
description | the pet that barks at the mailman                          | dog
description | the animal you ride with a saddle                          | horse
description | the woolly farm animal                                     | sheep
description | the black and white animal that gives us milk              | cow
description | the grey animal with a trunk                               | elephant
description | the big wild animal that hibernates in winter              | bear
description | the animal with the really long neck                       | giraffe
description | the thing that keeps the rain off your head                | umbrella
description | the thing men wear round the neck with a suit              | tie
description | the bag with wheels I take on trips                        | suitcase
description | the plastic disc you throw at the beach                    | frisbee
description | the long planks you slide down snow on                     | skis
description | the single board for riding down snowy slopes              | snowboard
description | something round to kick around the yard                    | sports ball
description | the thing you fly on a string in the wind                  | kite
description | the wooden club for hitting a baseball                     | baseball bat
description | the leather glove for catching                             | baseball glove
description | the board with four little wheels                          | skateboard
description | the board for riding waves                                 | surfboard
description | the stringed thing for hitting tennis balls                | tennis racket
description | the glass with a stem                                      | wine glass
description | the thing I drink my coffee from                           | cup
description | the pronged utensil for eating                             | fork
description | something sharp to cut the bread                           | knife
description | what I eat soup with                                       | spoon
description | the round dish for cereal                                  | bowl
description | the long yellow fruit                                      | banana
description | the crunchy red fruit                                      | apple
description | something between two slices of bread                      | sandwich
description | the green vegetable that looks like little trees           | broccoli
description | the orange root vegetable rabbits love                     | carrot
description | the flat round baked thing with cheese and tomato          | pizza
description | the fried ring of dough with a hole                        | donut
description | the dessert with candles on top at a birthday              | cake
description | something to sit on at the dinner table                    | chair
description | the long padded seat for several people in the living room | couch
description | the green leafy thing in a pot                             | potted plant
description | where someone sleeps at night                              | bed
description | where the family eats meals                                | dining table
modifier    | the parked red car                                         | car
modifier    | the blue Ming vase                                         | vase
modifier    | the flock of sheep in the field                            | sheep
modifier    | a pair of skis                                             | skis
modifier    | the red wine glass on the table                            | wine glass
modifier    | the pushbike leaning on the fence                          | bicycle
modifier    | the brown cow in the meadow                                | cow
modifier    | the zebra foal by the waterhole                            | zebra
modifier    | the pink toothbrush by the sink                            | toothbrush
modifier    | the small white dog on the sofa                            | dog
modifier    | the ginger cat asleep on the bed                           | cat
modifier    | the tall giraffe by the tree                               | giraffe
modifier    | the red London bus                                         | bus
modifier    | the blue pickup parked outside                             | truck
modifier    | the old wooden rowing boat                                 | boat
modifier    | the broken umbrella by the door                            | umbrella
modifier    | the striped silk tie                                       | tie
modifier    | the big blue suitcase                                      | suitcase
modifier    | the half-eaten sandwich on the plate                       | sandwich
modifier    | the chocolate cake on the counter                          | cake
modifier    | the ripe banana in the fruit bowl                          | banana
modifier    | the wooden kitchen chair                                   | chair
modifier    | the grey sofa in the lounge                                | couch
modifier    | my silver laptop                                           | laptop
modifier    | the cordless keyboard                                      | keyboard
modifier    | the steaming cup of coffee                                 | cup
modifier    | the dirty spoon in the sink                                | spoon
modifier    | the sharp kitchen knife                                    | knife
modifier    | the stop sign at the corner                                | stop sign
modifier    | the bench by the bus stop                                  | bench
modifier    | the pigeon perched on the lamppost                         | bird
modifier    | the fluffy white teddy                                     | teddy bear
synonym     | knapsack                                                   | backpack
synonym     | the ball                                                   | sports ball
synonym     | flatscreen                                                 | tv
synonym     | computer mouse                                             | mouse
synonym     | channel changer                                            | remote
synonym     | microwave oven                                             | microwave
synonym     | stove                                                      | oven
synonym     | range                                                      | oven
synonym     | washbasin                                                  | sink
synonym     | icebox                                                     | refrigerator
synonym     | tome                                                       | book
synonym     | shears                                                     | scissors
synonym     | blow dryer                                                 | hair drier
synonym     | motorcar                                                   | car
synonym     | big rig                                                    | truck
synonym     | red light                                                  | traffic light
synonym     | fire plug                                                  | fire hydrant
synonym     | water hydrant                                              | fire hydrant
synonym     | pussycat                                                   | cat
synonym     | mutt                                                       | dog
synonym     | steed                                                      | horse
synonym     | shoulder bag                                               | handbag
synonym     | roller bag                                                 | suitcase
synonym     | skate deck                                                 | skateboard
synonym     | racket                                                     | tennis racket
synonym     | tumbler                                                    | cup
synonym     | frank                                                      | hot dog
synonym     | divan                                                      | couch
synonym     | commode                                                    | toilet
synonym     | cellular phone                                             | cell phone
synonym     | bread toaster                                              | toaster
synonym     | moo cow                                                    | cow
hypernym    | pachyderm                                                  | elephant
hypernym    | table                                                      | dining table
hypernym    | stuffed animal                                             | teddy bear
hypernym    | aircraft                                                   | airplane
hypernym    | rolling stock                                              | train
hypernym    | poultry                                                    | bird
hypernym    | citrus fruit                                               | orange
hypernym    | root vegetable                                             | carrot
hypernym    | computer                                                   | laptop
hypernym    | pointing device                                            | mouse
hypernym    | telephone                                                  | cell phone
hypernym    | timepiece                                                  | clock
hypernym    | plush toy                                                  | teddy bear
hyponym     | a pedestrian                                               | person
hyponym     | clutch                                                     | handbag
hyponym     | dessert fork                                               | fork
hyponym     | red delicious                                              | apple
hyponym     | tangerine                                                  | orange
hyponym     | bonsai                                                     | potted plant
hyponym     | four-poster                                                | bed
hyponym     | mini-fridge                                                | refrigerator
hyponym     | clock tower                                                | clock
hyponym     | urn                                                        | vase
hyponym     | bud vase                                                   | vase
hyponym     | motor scooter                                              | motorcycle
hyponym     | black bear                                                 | bear
hyponym     | plains zebra                                               | zebra
hyponym     | day pack                                                   | backpack
hyponym     | malibu board                                               | surfboard
hyponym     | glass bottle                                               | bottle
hyponym     | rice bowl                                                  | bowl
hyponym     | deep dish                                                  | pizza
hyponym     | Grevy's zebra                                              | zebra
hyponym     | pinking shears                                             | scissors
regional    | bakkie                                                     | truck
regional    | ute                                                        | truck
regional    | the robot at the intersection                              | traffic light
regional    | tusker                                                     | elephant
regional    | bookbag                                                    | backpack
regional    | bumbershoot                                                | umbrella
regional    | pocketbook                                                 | handbag
regional    | sanger                                                     | sandwich
regional    | timbit                                                     | donut
regional    | Victoria sponge                                            | cake
regional    | davenport                                                  | couch
regional    | the john                                                   | toilet
regional    | idiot box                                                  | tv
regional    | four-wheeler                                               | car
regional    | two-wheeler                                                | motorcycle
regional    | matatu                                                     | bus
regional    | satsuma                                                    | orange
regional    | the bog                                                    | toilet
brand       | Wham-O disc                                                | frisbee
brand       | Rossignol                                                  | skis
brand       | Burton                                                     | snowboard
brand       | Rawlings                                                   | baseball glove
brand       | a Coke bottle                                              | bottle
brand       | Nathan's                                                   | hot dog
brand       | Samsung QLED                                               | tv
brand       | ThinkPad                                                   | laptop
brand       | Magic Mouse                                                | mouse
brand       | Wiimote                                                    | remote
brand       | AGA                                                        | oven
brand       | Dualit                                                     | toaster
brand       | Sub-Zero                                                   | refrigerator
brand       | a Penguin paperback                                        | book
brand       | Sonicare                                                   | toothbrush
brand       | Airbus A320                                                | airplane
misspelling | parking meeter                                             | parking meter
misspelling | hrose                                                      | horse
misspelling | girrafe                                                    | giraffe
misspelling | frisbie                                                    | frisbee
misspelling | basebal bat                                                | baseball bat
misspelling | baseball glvoe                                             | baseball glove
misspelling | tenis raket                                                | tennis racket
misspelling | bowel                                                      | bowl
misspelling | aple                                                       | apple
misspelling | broccolli                                                  | broccoli
misspelling | doghnut                                                    | donut
misspelling | toster                                                     | toaster
misspelling | sinkk                                                      | sink
misspelling | clok                                                       | clock
misspelling | hair driar                                                 | hair drier
misspelling | spooon                                                     | spoon
variant     | stop-sign                                                  | stop sign
variant     | parking metre                                              | parking meter
variant     | bunch of bananas                                           | banana
variant     | mice                                                       | mouse
variant     | Giraffe                                                    | giraffe
variant     | neck-tie                                                   | tie
variant     | kites                                                      | kite
variant     | wineglasses                                                | wine glass
variant     | doughnuts                                                  | donut
variant     | blowdryer                                                  | hair drier
variant     | hair-dryer                                                 | hair drier
loanword    | la persona                                                 | person
loanword    | avión                                                      | airplane
loanword    | guagua                                                     | bus
loanword    | bateau                                                     | boat
loanword    | boca de incendios                                          | fire hydrant
loanword    | bankje                                                     | bench
loanword    | le chat                                                    | cat
loanword    | Bär                                                        | bear
loanword    | bhalu                                                      | bear
loanword    | sac à dos                                                  | backpack
loanword    | nekutai                                                    | tie
loanword    | planche à roulettes                                        | skateboard
loanword    | Surfbrett                                                  | surfboard
loanword    | raqueta                                                    | tennis racket
loanword    | bouteille                                                  | bottle
loanword    | garrafa                                                    | bottle
loanword    | koppu                                                      | cup
loanword    | garfo                                                      | fork
loanword    | tigela                                                     | bowl
loanword    | maçã                                                       | apple
loanword    | laranja                                                    | orange
loanword    | Möhre                                                      | carrot
loanword    | pancho                                                     | hot dog
loanword    | cachorro-quente                                            | hot dog
loanword    | pastel                                                     | cake
loanword    | cadeira                                                    | chair
loanword    | stoel                                                      | chair
loanword    | plante en pot                                              | potted plant
loanword    | beddo                                                      | bed
loanword    | tavolo da pranzo                                           | dining table
loanword    | toire                                                      | toilet
loanword    | televisão                                                  | tv
loanword    | ordinateur portable                                        | laptop
loanword    | controle remoto                                            | remote
loanword    | teclado                                                    | keyboard
loanword    | clavier                                                    | keyboard
loanword    | toetsenbord                                                | keyboard
loanword    | celular                                                    | cell phone
loanword    | telemóvel                                                  | cell phone
loanword    | Mikrowelle                                                 | microwave
loanword    | denshi renji                                               | microwave
loanword    | le four                                                    | oven
loanword    | grille-pain                                                | toaster
loanword    | hon                                                        | book
loanword    | bici                                                       | bicycle
loanword    | papalote                                                   | kite
loanword    | pipa                                                       | kite
loanword    | faca                                                       | knife
loanword    | naifu                                                      | knife
loanword    | tesoura                                                    | scissors
loanword    | schaar                                                     | scissors
loanword    | tandenborstel                                              | toothbrush
loanword    | escova de dentes                                           | toothbrush
""",
}

# kind | query
_PROBES: dict[str, str] = {
    "office": """
near        | cork board
near        | desktop tower
near        | e-reader
near        | messenger bag
near        | ceiling fan
near        | letter tray
near        | flower vase
near        | pinboard
near        | flipchart
near        | PC tower
shares-word | street lamp
shares-word | chair lift
shares-word | desk bell
shares-word | desk mat
shares-word | desk toy
shares-word | blood pressure monitor
shares-word | painkiller tablets
shares-word | water jug
other       | the fish tank
other       | dartboard
other       | the wall calendar
other       | something to staple papers together
other       | take me to the elevator
other       | a pair of scissors
other       | the radiator
other       | go to the coffee machine
""",
    "living": """
near        | projector
near        | chandelier
near        | piano stool
near        | bar cart
near        | sideboard
near        | china cabinet
near        | electric piano
near        | set-top box
near        | computer monitor
near        | tapestry
shares-word | stand mixer
shares-word | table tennis
shares-word | power plant
shares-word | pin cushion
shares-word | whoopee cushion
shares-word | coffee beans
shares-word | guitar tuner
shares-word | picture window
other       | go to the fireplace
other       | the dog bed
other       | the window
other       | a board game
other       | the radiator under the window
other       | the cat
other       | the ceiling fan
other       | find the Xbox
""",
    "bedroom": """
near        | bench
near        | laundry bag
near        | dressing table
near        | stuffed animal
near        | smartphone
near        | candle
near        | glass of water
near        | coffee cup
near        | tote bag
near        | purse
shares-word | flower bed
shares-word | wheelchair
shares-word | rear-view mirror
shares-word | sports car
shares-word | a bag of crisps
shares-word | lamp post
shares-word | bedpan
shares-word | dog bed
other       | find my slippers
other       | the ironing board
other       | the radiator
other       | the fish tank
other       | the air conditioner
other       | the thing that plays music
other       | go to the window
other       | my jewellery box
""",
    "kitchen": """
near        | pitcher
near        | saucer
near        | tray
near        | apron
near        | dining chair
near        | newspaper
near        | chandelier
near        | dish brush
near        | espresso machine
near        | juicer
near        | waffle iron
near        | panini press
near        | pressure cooker
near        | Instant Pot
near        | ice bucket
near        | water jug
near        | carafe
near        | baking sheet
near        | grater
near        | salt shaker
shares-word | spice rack
shares-word | wine rack
shares-word | picture book
shares-word | kettlebell
shares-word | Apple Watch
shares-word | apple pie
shares-word | glass cleaner
shares-word | stovetop espresso maker
shares-word | table tennis table
shares-word | lamp post
shares-word | bread bin
shares-word | bottle brush
shares-word | glass door
shares-word | towel hook
shares-word | coffee table book
other       | can opener
other       | go to the back door
other       | the washing machine
other       | the ironing board
other       | the vacuum cleaner
other       | a pair of scissors
other       | the high chair
other       | something to blend a smoothie in
other       | the thing that grinds coffee beans
other       | where's the fire extinguisher
other       | the cat
other       | the mop and bucket
other       | the pantry
other       | the spice jars
other       | a box of matches
""",
    "openoffice": """
near        | blackboard
near        | staple remover
near        | drinking fountain
near        | bar stool
near        | messenger bag
near        | side table
near        | floor lamp
near        | window blinds
near        | drinking glass
near        | staple gun
near        | lectern
near        | easel
near        | pinboard
near        | notice board
near        | bulletin board
near        | phone charger
near        | power strip
near        | router
shares-word | coffee table book
shares-word | desk organizer
shares-word | plant mister
shares-word | filing tray
shares-word | baby monitor
shares-word | laptop charger
shares-word | foosball table
shares-word | desk bell
shares-word | desk toy
shares-word | desk mat
shares-word | desk calendar
shares-word | chair lift
shares-word | coffee grinder
shares-word | coffee beans
other       | go to the elevator
other       | the first-aid kit
other       | the fire exit
other       | find the ping pong table
other       | the server rack
other       | the aquarium
other       | a pair of scissors
other       | something to shred documents with
other       | the microwave in the kitchenette
other       | the piano
other       | the fire alarm
other       | the kitchenette
other       | the bike rack
other       | a box of tissues
""",
    "apartment": """
near        | clothes drying rack
near        | bar stool
near        | ottoman
near        | chandelier
near        | kitchen knife
near        | jar
near        | couch
near        | loveseat
near        | pouffe
near        | footstool
near        | vanity table
near        | coat stand
near        | clothes rail
near        | belt
near        | scarf
near        | wallet
near        | duffel bag
near        | soap dispenser
shares-word | shoehorn
shares-word | paper towel
shares-word | cutting mat
shares-word | table salt
shares-word | chair lift
shares-word | bed bug
shares-word | book end
shares-word | shoe box
shares-word | rear-view mirror
shares-word | table tennis
shares-word | bedpan
shares-word | flower bed
shares-word | car alarm
shares-word | kettle chips
other       | go to the front door
other       | the washing machine
other       | find the vacuum
other       | the ironing board
other       | the dog
other       | the fish tank
other       | the radiator
other       | the balcony
other       | a pair of scissors
other       | something to iron my shirts on
other       | the thing that washes the dishes
other       | the piano
other       | the front door
other       | the thermostat
""",
    "coco": """
near        | pitcher
near        | dinner plate
near        | whisk
near        | drone
near        | footstool
near        | hammock
near        | llama
near        | rhino
near        | rat
near        | sled
near        | roller skates
near        | soda can
near        | newspaper
near        | yield sign
near        | tank
near        | bulldozer
near        | excavator
near        | segway
near        | hoverboard
near        | toboggan
near        | snowshoes
near        | boomerang
near        | dartboard
near        | bowling pin
near        | catcher's mask
near        | lacrosse stick
near        | squash racket
near        | jump rope
near        | yo-yo
near        | paper plane
near        | blimp
near        | give way sign
near        | no entry sign
near        | speed bump
near        | bollard
near        | vending machine
shares-word | sea lion
shares-word | catfish
shares-word | doghouse
shares-word | seahorse
shares-word | cowboy hat
shares-word | gummy bear
shares-word | train station
shares-word | fireplace
shares-word | parking lot
shares-word | tennis court
shares-word | pitchfork
shares-word | flower bed
shares-word | bookmark
shares-word | cat tree
shares-word | dog food
shares-word | sheepskin rug
shares-word | birdhouse
shares-word | bus ticket
shares-word | train track
shares-word | boathouse
shares-word | fire alarm
shares-word | ski lift
shares-word | ballpoint pen
shares-word | skate park
shares-word | banana bread
shares-word | hot dog stand
other       | the swimming pool
other       | the lighthouse
other       | a windmill
other       | a pair of sneakers
other       | the guitar
other       | the drum kit
other       | a hammer
other       | the fountain
other       | something to hang my coat on
other       | the thing you vacuum the floor with
other       | a box of cereal
other       | the piano
other       | a ladder
other       | go to the tent
other       | the candle on the table
other       | a flashlight
other       | the mirror
other       | a jar of honey
other       | the fish in the tank
other       | the traffic cone
other       | a lawn mower
other       | the microscope
other       | a bucket
other       | the calendar on the wall
other       | the broom
other       | a shopping cart
""",
}


def blind_pairs() -> list[BlindPair]:
    """Every (scene, query, intended class, kind), in file order."""
    return pairs_from(_PAIRS)


def blind_probes() -> list[BlindProbe]:
    """Every absent-object probe (scene, query, kind): no class of that scene is what the query names."""
    return probes_from(_PROBES)


def half_of(scene: str, query: str) -> str:
    """'blind7-A' or 'blind7-B', by the parity of sha1("round8|scene|query")'s first byte: fixed before any result."""
    return hashed_half(scene, query, salt="round8", halves=("blind7-A", "blind7-B"))
