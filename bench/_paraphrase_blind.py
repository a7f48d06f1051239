"""The BLIND held-back paraphrase set (issue 16, round 3): (scene, query, intended class) pairs and absent probes.

Written by hand, as users of a home/office robot would type them, by an engineer who saw neither the matcher
(mapper/vocab), its vocabulary program, nor the two earlier sets (bench/_paraphrase_pairs.py,
bench/_paraphrase_fresh.py), which were burnt by tuning. Committed before anything was run against it.

Scenes: the simulator's three rooms (labels as in mapper/sim/_layouts.py) and "coco", where all 80 COCO classes are
present. Every pair's intended class is the one object class of that scene a neutral reader would pick; every probe
names a thing none of the scene's classes is (often sharing a word with a present class, or a near neighbour).

Pair kinds: synonym, regional (British / American / Indian / other regional English), hypernym, hyponym, brand
(brand or genericised name), modifier (attributes, places, other objects' names around the head noun),
description (a short phrase instead of a name), misspelling, variant (plural / case / hyphen / spacing), loanword.
Probe kinds: shares-word (contains a present class's word), near (a near neighbour of a present class), other.

Halves: `half_of(scene, query)` is fixed by a hash, never by an outcome; both halves are held back ("blind-A" and
"blind-B"), the split only lets a later round tune on one of them if it must.
"""
from __future__ import annotations

import hashlib
from typing import NamedTuple

from ._paraphrase_pairs import SCENE_LABELS  # the same rooms and COCO classes as the earlier sets

PAIR_KINDS = ("synonym", "regional", "hypernym", "hyponym", "brand", "modifier", "description", "misspelling",
              "variant", "loanword")
PROBE_KINDS = ("shares-word", "near", "other")


class BlindPair(NamedTuple):
    scene: str
    query: str
    intended_class: str
    kind: str


class BlindProbe(NamedTuple):
    scene: str
    query: str
    kind: str


# kind | query | intended class
_PAIRS = {
    "office": """
synonym     | rucksack                          | backpack
synonym     | knapsack                          | backpack
regional    | school bag                        | backpack
regional    | bookbag                           | backpack
synonym     | daypack                           | backpack
hypernym    | bag                               | backpack
modifier    | the small red backpack            | backpack
misspelling | bakpack                           | backpack
variant     | Back-pack                         | backpack
description | the bag I carry on my back        | backpack
brand       | the JanSport bag                  | backpack
synonym     | bookcase                          | bookshelf
hypernym    | shelf                             | bookshelf
regional    | book rack                         | bookshelf
modifier    | the wooden bookshelf              | bookshelf
variant     | book shelf                        | bookshelf
misspelling | bookshlef                         | bookshelf
description | where the books are kept          | bookshelf
brand       | the Billy bookcase                | bookshelf
hyponym     | filing cabinet                    | cabinet
regional    | file cabinet                      | cabinet
synonym     | drawer unit                       | cabinet
modifier    | the grey metal cabinet            | cabinet
misspelling | cabnet                            | cabinet
variant     | Cabinets                          | cabinet
modifier    | the wooden desk                   | desk
synonym     | work desk                         | desk
hyponym     | computer desk                     | desk
modifier    | the big desk                      | desk
misspelling | dsek                              | desk
variant     | DESK                              | desk
synonym     | computer monitor                  | desktop monitor
synonym     | monitor                           | desktop monitor
synonym     | computer screen                   | desktop monitor
synonym     | PC screen                         | desktop monitor
regional    | VDU                               | desktop monitor
modifier    | the black monitor on the desk     | desktop monitor
misspelling | moniter                           | desktop monitor
variant     | desktop-monitor                   | desktop monitor
brand       | the Dell monitor                  | desktop monitor
hyponym     | floor lamp                        | lamp
regional    | standard lamp                     | lamp
synonym     | standing lamp                     | lamp
hypernym    | light                             | lamp
modifier    | the tall lamp                     | lamp
misspelling | lmap                              | lamp
variant     | Lamps                             | lamp
loanword    | lámpara                           | lamp
synonym     | swivel chair                      | office chair
synonym     | desk chair                        | office chair
synonym     | computer chair                    | office chair
regional    | revolving chair                   | office chair
hypernym    | chair                             | office chair
hypernym    | seat                              | office chair
modifier    | the blue office chair             | office chair
modifier    | the chair at the desk             | office chair
misspelling | ofice chair                       | office chair
variant     | office-chair                      | office chair
variant     | Office Chairs                     | office chair
description | the chair with wheels             | office chair
brand       | the Herman Miller chair           | office chair
synonym     | houseplant                        | plant
synonym     | potted plant                      | plant
regional    | pot plant                         | plant
hyponym     | ficus                             | plant
hyponym     | monstera                          | plant
modifier    | the tall green plant              | plant
modifier    | the plant in the corner           | plant
misspelling | plnat                             | plant
variant     | Plants                            | plant
loanword    | planta                            | plant
description | the green leafy thing in a pot    | plant
hyponym     | laser printer                     | printer
hyponym     | inkjet printer                    | printer
regional    | printing machine                  | printer
modifier    | the white printer on the cabinet  | printer
misspelling | printr                            | printer
variant     | PRINTER                           | printer
brand       | the HP printer                    | printer
description | the machine that prints documents | printer
hyponym     | conference table                  | table
hyponym     | meeting table                     | table
modifier    | the wooden table                  | table
variant     | Tables                            | table
brand       | iPad                              | tablet
brand       | Galaxy Tab                        | tablet
synonym     | tablet computer                   | tablet
synonym     | tablet PC                         | tablet
modifier    | the black tablet on the desk      | tablet
misspelling | tablit                            | tablet
variant     | Tablets                           | tablet
description | the touchscreen gadget            | tablet
regional    | trash can                         | trash bin
regional    | garbage can                       | trash bin
regional    | rubbish bin                       | trash bin
regional    | dustbin                           | trash bin
synonym     | waste bin                         | trash bin
synonym     | wastebasket                       | trash bin
regional    | wastepaper basket                 | trash bin
hypernym    | bin                               | trash bin
modifier    | the green bin                     | trash bin
misspelling | garbge can                        | trash bin
variant     | trash-bin                         | trash bin
variant     | trashcan                          | trash bin
description | the thing I throw garbage in      | trash bin
hypernym    | bottle                            | water bottle
regional    | drinks bottle                     | water bottle
regional    | sipper                            | water bottle
brand       | Hydro Flask                       | water bottle
brand       | my Nalgene                        | water bottle
modifier    | the blue water bottle             | water bottle
modifier    | the bottle on the desk            | water bottle
misspelling | watter bottle                     | water bottle
variant     | waterbottle                       | water bottle
synonym     | dry erase board                   | whiteboard
synonym     | marker board                      | whiteboard
hypernym    | board                             | whiteboard
variant     | white board                       | whiteboard
variant     | white-board                       | whiteboard
misspelling | whitebord                         | whiteboard
modifier    | the big whiteboard on the wall    | whiteboard
description | the board you write on with markers | whiteboard
""",
    "living": """
synonym     | couch                             | sofa
regional    | settee                            | sofa
regional    | chesterfield                      | sofa
regional    | three-seater                      | sofa
modifier    | the grey sofa                     | sofa
modifier    | the big couch                     | sofa
loanword    | sofá                              | sofa
variant     | Sofas                             | sofa
misspelling | soffa                             | sofa
misspelling | coutch                            | sofa
description | the long seat for three people    | sofa
regional    | throw pillow                      | cushion
regional    | scatter cushion                   | cushion
modifier    | sofa cushion                      | cushion
modifier    | the orange cushion                | cushion
variant     | cushions                          | cushion
misspelling | cusion                            | cushion
loanword    | cojín                             | cushion
description | the soft square thing on the couch | cushion
regional    | center table                      | coffee table
regional    | centre table                      | coffee table
regional    | cocktail table                    | coffee table
description | the low table in front of the sofa | coffee table
modifier    | the dark wooden coffee table      | coffee table
misspelling | coffe table                       | coffee table
variant     | coffee-table                      | coffee table
variant     | Coffee Tables                     | coffee table
regional    | tv unit                           | tv stand
synonym     | tv cabinet                        | tv stand
synonym     | media console                     | tv stand
regional    | entertainment center              | tv stand
synonym     | television stand                  | tv stand
description | the cabinet under the tv          | tv stand
variant     | TV-stand                          | tv stand
misspelling | tv stnd                           | tv stand
regional    | tv bench                          | tv stand
synonym     | television                        | tv
regional    | telly                             | tv
synonym     | TV set                            | tv
variant     | T.V.                              | tv
synonym     | flat screen                       | tv
hyponym     | smart tv                          | tv
modifier    | the black tv                      | tv
misspelling | televison                         | tv
misspelling | telivision                        | tv
brand       | the Samsung TV                    | tv
regional    | idiot box                         | tv
loanword    | Fernseher                         | tv
hyponym     | acoustic guitar                   | guitar
misspelling | guiter                            | guitar
misspelling | gitar                             | guitar
loanword    | guitarra                          | guitar
description | the instrument with six strings   | guitar
hypernym    | musical instrument                | guitar
hypernym    | instrument                        | guitar
variant     | Guitars                           | guitar
modifier    | the wooden guitar                 | guitar
brand       | the Yamaha guitar                 | guitar
hyponym     | floor lamp                        | lamp
regional    | standard lamp                     | lamp
synonym     | standing lamp                     | lamp
modifier    | the lamp in the corner            | lamp
hypernym    | light                             | lamp
misspelling | lampp                             | lamp
hyponym     | reading lamp                      | lamp
synonym     | houseplant                        | plant
regional    | pot plant                         | plant
synonym     | indoor plant                      | plant
modifier    | the potted plant                  | plant
hypernym    | greenery                          | plant
misspelling | plnt                              | plant
variant     | PLANT                             | plant
synonym     | bookcase                          | bookshelf
variant     | book shelf                        | bookshelf
synonym     | shelving unit                     | bookshelf
hypernym    | shelves                           | bookshelf
modifier    | the tall bookshelf                | bookshelf
misspelling | bookself                          | bookshelf
regional    | book rack                         | bookshelf
description | where the books are               | bookshelf
variant     | arm chair                         | armchair
synonym     | easy chair                        | armchair
hyponym     | wingback chair                    | armchair
hyponym     | club chair                        | armchair
hypernym    | chair                             | armchair
modifier    | the red armchair                  | armchair
misspelling | armchiar                          | armchair
loanword    | fauteuil                          | armchair
description | the single seat with arms         | armchair
synonym     | accent chair                      | armchair
regional    | end table                         | side table
regional    | lamp table                        | side table
modifier    | the small round side table        | side table
variant     | side-table                        | side table
variant     | sidetable                         | side table
misspelling | side tabel                        | side table
description | the little table beside the sofa  | side table
synonym     | occasional table                  | side table
modifier    | flower vase                       | vase
modifier    | the blue vase                     | vase
misspelling | vaze                              | vase
variant     | Vases                             | vase
modifier    | the vase on the tv stand          | vase
description | the container for cut flowers     | vase
loanword    | jarrón                            | vase
synonym     | painting                          | picture
modifier    | framed picture                    | picture
synonym     | artwork                           | picture
synonym     | wall art                          | picture
modifier    | the picture on the wall           | picture
synonym     | picture frame                     | picture
misspelling | pictrue                           | picture
hyponym     | canvas print                      | picture
description | the framed art hanging on the wall | picture
variant     | Pictures                          | picture
""",
    "bedroom": """
hyponym     | double bed                        | bed
hyponym     | king size bed                     | bed
synonym     | bedstead                          | bed
description | the thing you sleep on            | bed
loanword    | cama                              | bed
variant     | Beds                              | bed
modifier    | the wooden bed                    | bed
misspelling | bedd                              | bed
variant     | pillows                           | pillow
synonym     | bed pillow                        | pillow
modifier    | the white pillow                  | pillow
misspelling | pilow                             | pillow
loanword    | almohada                          | pillow
description | what I rest my head on at night   | pillow
modifier    | the pillow on the bed             | pillow
regional    | bedside table                     | nightstand
synonym     | night table                       | nightstand
regional    | bedside cabinet                   | nightstand
variant     | night stand                       | nightstand
variant     | night-stand                       | nightstand
misspelling | nighstand                         | nightstand
regional    | bedside locker                    | nightstand
description | the small table next to the bed   | nightstand
modifier    | the wooden nightstand             | nightstand
hyponym     | bedside lamp                      | lamp
hyponym     | table lamp                        | lamp
hyponym     | reading lamp                      | lamp
regional    | night lamp                        | lamp
modifier    | the lamp on the nightstand        | lamp
variant     | lamps                             | lamp
regional    | closet                            | wardrobe
loanword    | armoire                           | wardrobe
regional    | almirah                           | wardrobe
synonym     | clothes cupboard                  | wardrobe
hypernym    | cupboard                          | wardrobe
modifier    | the white wardrobe                | wardrobe
misspelling | wardorbe                          | wardrobe
variant     | Wardrobes                         | wardrobe
description | where I hang my clothes           | wardrobe
loanword    | Kleiderschrank                    | wardrobe
regional    | study table                       | desk
hyponym     | writing desk                      | desk
hyponym     | computer desk                     | desk
modifier    | the wooden desk                   | desk
misspelling | desck                             | desk
variant     | Desks                             | desk
modifier    | desk chair                        | chair
modifier    | the wooden chair                  | chair
modifier    | the chair at the desk             | chair
hypernym    | seat                              | chair
misspelling | chiar                             | chair
loanword    | silla                             | chair
variant     | Chairs                            | chair
synonym     | rucksack                          | backpack
regional    | school bag                        | backpack
modifier    | the blue backpack                 | backpack
variant     | back pack                         | backpack
misspelling | backpak                           | backpack
loanword    | mochila                           | backpack
synonym     | daypack                           | backpack
regional    | bookbag                           | backpack
synonym     | knapsack                          | backpack
synonym     | gym bag                           | sports bag
synonym     | duffel bag                        | sports bag
variant     | duffle bag                        | sports bag
regional    | holdall                           | sports bag
regional    | kit bag                           | sports bag
modifier    | the black sports bag              | sports bag
variant     | sportsbag                         | sports bag
variant     | sports-bag                        | sports bag
misspelling | sprots bag                        | sports bag
description | the bag I take to the gym         | sports bag
brand       | the Adidas duffel                 | sports bag
hypernym    | bottle                            | water bottle
modifier    | the pink water bottle             | water bottle
regional    | sipper                            | water bottle
regional    | drinks bottle                     | water bottle
misspelling | water botle                       | water bottle
modifier    | the bottle on the desk            | water bottle
variant     | Water Bottles                     | water bottle
synonym     | drinking bottle                   | water bottle
brand       | my Stanley bottle                 | water bottle
synonym     | notebook computer                 | laptop
brand       | MacBook                           | laptop
brand       | ThinkPad                          | laptop
synonym     | laptop computer                   | laptop
variant     | lap top                           | laptop
misspelling | labtop                            | laptop
hypernym    | computer                          | laptop
modifier    | the silver laptop                 | laptop
modifier    | the laptop on the desk            | laptop
synonym     | portable computer                 | laptop
loanword    | portátil                          | laptop
brand       | Chromebook                        | laptop
synonym     | notebook PC                       | laptop
synonym     | houseplant                        | plant
modifier    | the small plant                   | plant
synonym     | indoor plant                      | plant
synonym     | potted plant                      | plant
variant     | plants                            | plant
misspelling | palnt                             | plant
synonym     | looking glass                     | mirror
hyponym     | full-length mirror                | mirror
regional    | dressing mirror                   | mirror
hyponym     | standing mirror                   | mirror
misspelling | mirorr                            | mirror
variant     | Mirrors                           | mirror
loanword    | espejo                            | mirror
description | the thing I check my reflection in | mirror
modifier    | the tall mirror                   | mirror
hyponym     | cheval mirror                     | mirror
regional    | hamper                            | laundry basket
synonym     | laundry hamper                    | laundry basket
synonym     | clothes hamper                    | laundry basket
regional    | washing basket                    | laundry basket
regional    | linen basket                      | laundry basket
synonym     | dirty clothes basket              | laundry basket
hypernym    | basket                            | laundry basket
modifier    | the wicker laundry basket         | laundry basket
misspelling | laundary basket                   | laundry basket
variant     | laundry-basket                    | laundry basket
description | where the dirty clothes go        | laundry basket
synonym     | clothes basket                    | laundry basket
""",
    "coco": """
hyponym     | man                               | person
hyponym     | woman                             | person
hyponym     | child                             | person
synonym     | human                             | person
hyponym     | pedestrian                        | person
hyponym     | kid                               | person
regional    | push bike                         | bicycle
regional    | cycle                             | bicycle
misspelling | bycicle                           | bicycle
hyponym     | road bike                         | bicycle
variant     | Bicycles                          | bicycle
loanword    | bicicleta                         | bicycle
synonym     | automobile                        | car
hyponym     | sedan                             | car
regional    | saloon car                        | car
hyponym     | hatchback                         | car
modifier    | the red car                       | car
variant     | Cars                              | car
synonym     | motorbike                         | motorcycle
misspelling | motorcyle                         | motorcycle
brand       | Harley-Davidson                   | motorcycle
variant     | Motorcycles                       | motorcycle
regional    | aeroplane                         | airplane
synonym     | plane                             | airplane
synonym     | aircraft                          | airplane
hyponym     | jet                               | airplane
hyponym     | airliner                          | airplane
variant     | air plane                         | airplane
brand       | Boeing 747                        | airplane
hyponym     | double-decker bus                 | bus
hyponym     | school bus                        | bus
variant     | buses                             | bus
loanword    | autobus                           | bus
synonym     | locomotive                        | train
regional    | railway train                     | train
hyponym     | freight train                     | train
variant     | Trains                            | train
regional    | lorry                             | truck
hyponym     | pickup truck                      | truck
hyponym     | dump truck                        | truck
misspelling | truk                              | truck
regional    | 18-wheeler                        | truck
synonym     | ship                              | boat
hyponym     | sailboat                          | boat
hyponym     | canoe                             | boat
regional    | rowing boat                       | boat
hyponym     | yacht                             | boat
variant     | boats                             | boat
regional    | traffic signal                    | traffic light
regional    | stoplight                         | traffic light
variant     | traffic lights                    | traffic light
misspelling | trafic light                      | traffic light
variant     | traffic-light                     | traffic light
synonym     | hydrant                           | fire hydrant
regional    | fireplug                          | fire hydrant
misspelling | fire hidrant                      | fire hydrant
variant     | Fire-Hydrant                      | fire hydrant
variant     | stop-sign                         | stop sign
description | the red octagonal sign            | stop sign
variant     | STOP sign                         | stop sign
regional    | parking metre                     | parking meter
variant     | parking-meter                     | parking meter
hyponym     | park bench                        | bench
modifier    | the wooden bench                  | bench
variant     | benches                           | bench
hyponym     | sparrow                           | bird
hyponym     | pigeon                            | bird
hyponym     | parrot                            | bird
variant     | Birds                             | bird
loanword    | pájaro                            | bird
hyponym     | kitten                            | cat
synonym     | kitty                             | cat
hyponym     | tabby                             | cat
modifier    | the black cat                     | cat
regional    | moggy                             | cat
variant     | Cats                              | cat
hyponym     | puppy                             | dog
synonym     | hound                             | dog
hyponym     | labrador                          | dog
hyponym     | golden retriever                  | dog
synonym     | pooch                             | dog
variant     | Dogs                              | dog
loanword    | perro                             | dog
hyponym     | pony                              | horse
hyponym     | stallion                          | horse
hyponym     | mare                              | horse
variant     | horses                            | horse
hyponym     | lamb                              | sheep
hyponym     | ewe                               | sheep
misspelling | sheeps                            | sheep
hyponym     | calf                              | cow
hyponym     | dairy cow                         | cow
variant     | cows                              | cow
synonym     | cattle                            | cow
misspelling | elephent                          | elephant
modifier    | baby elephant                     | elephant
variant     | Elephants                         | elephant
hyponym     | grizzly bear                      | bear
hyponym     | polar bear                        | bear
hyponym     | brown bear                        | bear
variant     | zebras                            | zebra
misspelling | zeebra                            | zebra
variant     | giraffes                          | giraffe
misspelling | girafe                            | giraffe
synonym     | rucksack                          | backpack
regional    | school bag                        | backpack
synonym     | knapsack                          | backpack
regional    | brolly                            | umbrella
hyponym     | parasol                           | umbrella
misspelling | umberella                         | umbrella
hyponym     | golf umbrella                     | umbrella
variant     | hand bag                          | handbag
hyponym     | clutch bag                        | handbag
modifier    | the leather handbag               | handbag
synonym     | necktie                           | tie
variant     | neck tie                          | tie
variant     | ties                              | tie
hypernym    | luggage                           | suitcase
regional    | trolley bag                       | suitcase
modifier    | carry-on suitcase                 | suitcase
variant     | suit case                         | suitcase
brand       | Samsonite                         | suitcase
synonym     | flying disc                       | frisbee
misspelling | frisby                            | frisbee
variant     | Frisbees                          | frisbee
variant     | ski                               | skis
modifier    | pair of skis                      | skis
misspelling | skiis                             | skis
variant     | snow board                        | snowboard
regional    | football                          | sports ball
regional    | soccer ball                       | sports ball
hyponym     | basketball                        | sports ball
hyponym     | tennis ball                       | sports ball
hyponym     | volleyball                        | sports ball
hyponym     | cricket ball                      | sports ball
hypernym    | ball                              | sports ball
variant     | kites                             | kite
variant     | base ball bat                     | baseball bat
variant     | baseball bats                     | baseball bat
brand       | Louisville Slugger                | baseball bat
misspelling | basball bat                       | baseball bat
synonym     | baseball mitt                     | baseball glove
hyponym     | catcher's mitt                    | baseball glove
variant     | base ball glove                   | baseball glove
variant     | skate board                       | skateboard
misspelling | skatebord                         | skateboard
variant     | surf board                        | surfboard
misspelling | surfbaord                         | surfboard
regional    | tennis racquet                    | tennis racket
variant     | tennis-racket                     | tennis racket
misspelling | tenis racket                      | tennis racket
modifier    | plastic bottle                    | bottle
hyponym     | water bottle                      | bottle
hyponym     | wine bottle                       | bottle
hyponym     | beer bottle                       | bottle
variant     | Bottles                           | bottle
misspelling | botle                             | bottle
variant     | wineglass                         | wine glass
description | glass of wine                     | wine glass
variant     | Wine Glasses                      | wine glass
synonym     | mug                               | cup
hyponym     | coffee mug                        | cup
hyponym     | teacup                            | cup
hyponym     | coffee cup                        | cup
modifier    | the small red mug                 | cup
variant     | cups                              | cup
hyponym     | dinner fork                       | fork
variant     | forks                             | fork
hyponym     | kitchen knife                     | knife
hyponym     | butter knife                      | knife
variant     | knives                            | knife
hyponym     | steak knife                       | knife
hyponym     | teaspoon                          | spoon
hyponym     | soup spoon                        | spoon
variant     | spoons                            | spoon
misspelling | spon                              | spoon
hyponym     | cereal bowl                       | bowl
hyponym     | mixing bowl                       | bowl
variant     | bowls                             | bowl
hyponym     | soup bowl                         | bowl
variant     | bananas                           | banana
misspelling | bananna                           | banana
modifier    | the ripe banana                   | banana
variant     | apples                            | apple
modifier    | the red apple                     | apple
modifier    | green apple                       | apple
hyponym     | Granny Smith apple                | apple
misspelling | sandwhich                         | sandwich
regional    | sarnie                            | sandwich
hyponym     | sub sandwich                      | sandwich
hyponym     | club sandwich                     | sandwich
variant     | sandwiches                        | sandwich
variant     | oranges                           | orange
hyponym     | navel orange                      | orange
misspelling | brocoli                           | broccoli
misspelling | brocolli                          | broccoli
modifier    | head of broccoli                  | broccoli
variant     | carrots                           | carrot
misspelling | carot                             | carrot
modifier    | baby carrots                      | carrot
variant     | hotdog                            | hot dog
variant     | hot-dog                           | hot dog
variant     | pizzas                            | pizza
modifier    | slice of pizza                    | pizza
modifier    | pepperoni pizza                   | pizza
misspelling | pizzza                            | pizza
regional    | doughnut                          | donut
variant     | donuts                            | donut
modifier    | glazed donut                      | donut
brand       | Krispy Kreme doughnut             | donut
hyponym     | birthday cake                     | cake
variant     | cakes                             | cake
modifier    | chocolate cake                    | cake
loanword    | gateau                            | cake
hyponym     | dining chair                      | chair
variant     | chairs                            | chair
modifier    | wooden chair                      | chair
modifier    | plastic chair                     | chair
synonym     | sofa                              | couch
regional    | settee                            | couch
hyponym     | loveseat                          | couch
variant     | couches                           | couch
synonym     | houseplant                        | potted plant
hypernym    | plant                             | potted plant
regional    | pot plant                         | potted plant
variant     | potted-plant                      | potted plant
synonym     | indoor plant                      | potted plant
description | plant in a pot                    | potted plant
hyponym     | double bed                        | bed
hyponym     | bunk bed                          | bed
hyponym     | single bed                        | bed
variant     | beds                              | bed
description | something to sleep on             | bed
synonym     | kitchen table                     | dining table
synonym     | dinner table                      | dining table
variant     | dining-table                      | dining table
misspelling | dinning table                     | dining table
regional    | loo                               | toilet
regional    | WC                                | toilet
synonym     | lavatory                          | toilet
misspelling | toliet                            | toilet
variant     | toilets                           | toilet
synonym     | television                        | tv
regional    | telly                             | tv
synonym     | TV set                            | tv
hyponym     | flat-screen TV                    | tv
variant     | T.V.                              | tv
synonym     | notebook computer                 | laptop
brand       | MacBook                           | laptop
misspelling | labtop                            | laptop
synonym     | laptop computer                   | laptop
variant     | lap-top                           | laptop
synonym     | computer mouse                    | mouse
hyponym     | wireless mouse                    | mouse
hyponym     | optical mouse                     | mouse
brand       | Logitech mouse                    | mouse
synonym     | remote control                    | remote
hyponym     | tv remote                         | remote
regional    | clicker                           | remote
description | the remote for the tv             | remote
variant     | remotes                           | remote
synonym     | computer keyboard                 | keyboard
hyponym     | wireless keyboard                 | keyboard
misspelling | keyboad                           | keyboard
variant     | key board                         | keyboard
regional    | mobile phone                      | cell phone
regional    | mobile                            | cell phone
synonym     | smartphone                        | cell phone
variant     | cellphone                         | cell phone
brand       | iPhone                            | cell phone
brand       | Android phone                     | cell phone
variant     | cell-phone                        | cell phone
hypernym    | phone                             | cell phone
loanword    | móvil                             | cell phone
synonym     | microwave oven                    | microwave
variant     | micro wave                        | microwave
misspelling | micowave                          | microwave
variant     | microwaves                        | microwave
modifier    | baking oven                       | oven
variant     | ovens                             | oven
hyponym     | convection oven                   | oven
hyponym     | pop-up toaster                    | toaster
variant     | toasters                          | toaster
modifier    | bread toaster                     | toaster
misspelling | toastr                            | toaster
hyponym     | kitchen sink                      | sink
regional    | wash basin                        | sink
regional    | washbasin                         | sink
hyponym     | bathroom sink                     | sink
variant     | sinks                             | sink
synonym     | fridge                            | refrigerator
misspelling | refridgerator                     | refrigerator
regional    | fridge freezer                    | refrigerator
brand       | Frigidaire                        | refrigerator
loanword    | frigo                             | refrigerator
variant     | refrigerators                     | refrigerator
description | the appliance that keeps food cold | refrigerator
hyponym     | paperback                         | book
hyponym     | hardback                          | book
hyponym     | novel                             | book
hyponym     | textbook                          | book
variant     | books                             | book
loanword    | libro                             | book
hyponym     | wall clock                        | clock
hyponym     | alarm clock                       | clock
variant     | clocks                            | clock
description | the thing that tells the time     | clock
modifier    | flower vase                       | vase
variant     | vases                             | vase
misspelling | vaze                              | vase
modifier    | pair of scissors                  | scissors
misspelling | scisors                           | scissors
variant     | scissor                           | scissors
hyponym     | kitchen scissors                  | scissors
synonym     | teddy                             | teddy bear
synonym     | stuffed bear                      | teddy bear
variant     | teddybear                         | teddy bear
variant     | teddy-bear                        | teddy bear
regional    | soft toy bear                     | teddy bear
synonym     | plush bear                        | teddy bear
variant     | hair dryer                        | hair drier
variant     | hairdryer                         | hair drier
synonym     | blow dryer                        | hair drier
variant     | blow-dryer                        | hair drier
description | the device for drying hair        | hair drier
brand       | Dyson hair dryer                  | hair drier
variant     | tooth brush                       | toothbrush
hyponym     | electric toothbrush               | toothbrush
variant     | toothbrushes                      | toothbrush
variant     | tooth-brush                       | toothbrush
description | the thing I brush my teeth with   | toothbrush
""",
}

# kind | query
_PROBES = {
    "office": """
other       | sofa
other       | couch
other       | bed
other       | television
other       | refrigerator
other       | microwave
other       | guitar
other       | mirror
other       | pillow
other       | stapler
other       | scissors
other       | coffee machine
other       | wall clock
other       | projector
other       | fire extinguisher
other       | first aid kit
other       | umbrella
other       | coat rack
other       | calculator
other       | headphones
other       | telephone
other       | pedestal fan
near        | laptop
near        | notebook computer
near        | keyboard
near        | computer mouse
near        | stool
near        | bench
near        | sports bag
near        | gym bag
near        | suitcase
near        | handbag
near        | paper shredder
near        | coffee mug
near        | bean bag
shares-word | desk fan
shares-word | desk phone
shares-word | bottle opener
shares-word | water cooler
shares-word | whiteboard marker
shares-word | whiteboard eraser
shares-word | printer paper
shares-word | printer ink cartridge
shares-word | table tennis bat
shares-word | baby monitor
shares-word | tablet charger
shares-word | office phone
shares-word | bookend
shares-word | water glass
shares-word | desk organiser
""",
    "living": """
other       | bed
other       | fridge
other       | microwave
other       | printer
other       | whiteboard
other       | desk
other       | wardrobe
other       | mirror
other       | backpack
other       | laptop
other       | fireplace
other       | rug
other       | carpet
other       | curtains
other       | ceiling fan
other       | clock
other       | vacuum cleaner
other       | dog
other       | cat
other       | aquarium
other       | candle
other       | air conditioner
near        | ottoman
near        | footstool
near        | pouffe
near        | bean bag
near        | stool
near        | ukulele
near        | violin
near        | piano
near        | dining table
near        | dining chair
near        | speaker
near        | soundbar
near        | game console
near        | rocking chair
near        | remote control
near        | photo album
shares-word | tv remote
shares-word | coffee mug
shares-word | coffee maker
shares-word | guitar case
shares-word | guitar amp
shares-word | picture book
shares-word | book
shares-word | music stand
shares-word | coat stand
shares-word | table fan
shares-word | tv antenna
shares-word | guitar pick
shares-word | side plate
""",
    "bedroom": """
other       | sofa
other       | tv
other       | fridge
other       | microwave
other       | guitar
other       | alarm clock
other       | phone
other       | slippers
other       | shoes
other       | curtains
other       | ceiling fan
other       | air conditioner
other       | teddy bear
other       | hair dryer
other       | iron
other       | ironing board
other       | umbrella
other       | book
other       | glasses
other       | printer
other       | whiteboard
near        | suitcase
near        | handbag
near        | wallet
near        | tablet
near        | computer monitor
near        | stool
near        | computer mouse
near        | washing machine
shares-word | laptop charger
shares-word | laundry detergent
shares-word | water glass
shares-word | water jug
shares-word | desk fan
shares-word | sports shoes
shares-word | bottle opener
shares-word | basketball
shares-word | bed bug spray
shares-word | plant food
shares-word | chair cover
""",
    "coco": """
other       | lamp
other       | pillow
other       | cushion
other       | mirror
other       | wardrobe
other       | whiteboard
other       | printer
other       | curtain
other       | rug
other       | stapler
other       | pen
other       | headphones
other       | camera
other       | wallet
other       | sunglasses
other       | hat
other       | shoe
other       | kettle
other       | blender
other       | dishwasher
other       | washing machine
other       | towel
other       | soap
other       | toothpaste
other       | comb
other       | razor
other       | ladder
other       | guitar
other       | piano
other       | candle
other       | ceiling fan
other       | vacuum cleaner
other       | iron
near        | tablet
near        | plate
near        | cauliflower
near        | landline telephone
near        | cricket bat
near        | badminton racket
near        | stool
near        | ottoman
near        | lemon
near        | bagel
near        | tractor
near        | deer
near        | goat
near        | wolf
near        | tiger
near        | donkey
shares-word | bookshelf
shares-word | cupboard
shares-word | toilet paper
shares-word | toilet brush
shares-word | mouse pad
shares-word | mouse trap
shares-word | oven mitt
shares-word | baseball cap
shares-word | hair brush
shares-word | ski poles
shares-word | ski boots
shares-word | bicycle helmet
shares-word | car keys
shares-word | bird cage
shares-word | bird feeder
shares-word | dog leash
shares-word | umbrella stand
shares-word | stopwatch
shares-word | pizza cutter
shares-word | knife sharpener
shares-word | wine rack
shares-word | table lamp
shares-word | bookend
shares-word | phone charger
shares-word | tv stand
shares-word | laptop charger
shares-word | train ticket
shares-word | ironing board
shares-word | sports bag
shares-word | traffic cone
shares-word | fire extinguisher
shares-word | pineapple
""",
}


def _rows(text: str) -> list[list[str]]:
    return [[c.strip() for c in line.split("|")] for line in text.strip().splitlines() if line.strip()]


def pairs_from(tables: dict[str, str]) -> list[BlindPair]:
    """Every (scene, query, intended class, kind) of `kind | query | intended class` tables, in file order."""
    return [BlindPair(scene, q, label, kind) for scene, text in tables.items() for kind, q, label in _rows(text)]


def probes_from(tables: dict[str, str]) -> list[BlindProbe]:
    """Every absent-object probe (scene, query, kind) of `kind | query` tables, in file order."""
    return [BlindProbe(scene, q, kind) for scene, text in tables.items() for kind, q in _rows(text)]


def blind_pairs() -> list[BlindPair]:
    """Every (scene, query, intended class, kind), in file order."""
    return pairs_from(_PAIRS)


def blind_probes() -> list[BlindProbe]:
    """Every absent-object probe (scene, query, kind): no class of that scene is what the query names."""
    return probes_from(_PROBES)


def hashed_half(scene: str, query: str, *, salt: str, halves: tuple[str, str]) -> str:
    """halves[0] or halves[1] by the parity of sha1("salt|scene|query")'s first byte ("scene|query" with no salt):
    fixed by the text before any result; each round salts it, so its halves are not an earlier round's."""
    key = f"{salt}|{scene}|{query}" if salt else f"{scene}|{query}"
    return halves[0] if hashlib.sha1(key.encode()).digest()[0] % 2 == 0 else halves[1]


def half_of(scene: str, query: str) -> str:
    """'blind-A' or 'blind-B', by the parity of sha1("scene|query")'s first byte: fixed before any result."""
    return hashed_half(scene, query, salt="", halves=("blind-A", "blind-B"))
