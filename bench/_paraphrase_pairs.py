"""The paraphrase benchmark's queries: (scene, query, intended class) and absent-object probes (scene, query).

Written by hand, as a user would type them (the `HAND_*` tables), plus a generated share (`generated_pairs`): a typo
and a plural of every label. Hand-written lines were written from everyday usage, not copied from the vocabulary's
synonym lists; some do coincide with an LVIS synonym (a user does say "couch"), and the benchmark reports the share
that is a vocabulary name or synonym separately ("in lexicon").

Line format: "<kind> <query> => <intended class>"; kind: syn (synonym / paraphrase), hyper (a more general word),
hypo (a more specific word), mod (modifiers), typo, loan (a loan word / another language's word), var (plural,
case, spacing, request words). Absent lines: "<query>".
"""
from __future__ import annotations

SCENE_LABELS: dict[str, tuple[str, ...]] = {
    "office": ("desk", "desktop monitor", "office chair", "whiteboard", "bookshelf", "backpack", "water bottle",
               "tablet", "plant", "lamp", "table", "trash bin", "cabinet", "printer"),
    "living": ("sofa", "cushion", "coffee table", "tv stand", "tv", "guitar", "lamp", "plant", "bookshelf",
               "armchair", "side table", "vase", "picture"),
    "bedroom": ("bed", "pillow", "nightstand", "lamp", "wardrobe", "desk", "chair", "backpack", "sports bag",
                "water bottle", "laptop", "plant", "mirror", "laundry basket"),
    "coco": ("person", "bicycle", "car", "motorcycle", "airplane", "bus", "train", "truck", "boat", "traffic light",
             "fire hydrant", "stop sign", "parking meter", "bench", "bird", "cat", "dog", "horse", "sheep", "cow",
             "elephant", "bear", "zebra", "giraffe", "backpack", "umbrella", "handbag", "tie", "suitcase", "frisbee",
             "skis", "snowboard", "sports ball", "kite", "baseball bat", "baseball glove", "skateboard", "surfboard",
             "tennis racket", "bottle", "wine glass", "cup", "fork", "knife", "spoon", "bowl", "banana", "apple",
             "sandwich", "orange", "broccoli", "carrot", "hot dog", "pizza", "donut", "cake", "chair", "couch",
             "potted plant", "bed", "dining table", "toilet", "tv", "laptop", "mouse", "remote", "keyboard",
             "cell phone", "microwave", "oven", "toaster", "sink", "refrigerator", "book", "clock", "vase",
             "scissors", "teddy bear", "hair drier", "toothbrush"),
}

HAND_PAIRS = {
    "office": """
syn writing desk => desk
syn work desk => desk
syn computer desk => desk
mod wooden desk => desk
mod the office desk => desk
var desks => desk
syn monitor => desktop monitor
syn computer monitor => desktop monitor
syn computer screen => desktop monitor
syn pc monitor => desktop monitor
mod black monitor => desktop monitor
syn computer display => desktop monitor
syn lcd screen => desktop monitor
syn swivel chair => office chair
syn desk chair => office chair
syn rolling chair => office chair
mod blue office chair => office chair
syn computer chair => office chair
hyper chair => office chair
syn task chair => office chair
var office chairs => office chair
syn white board => whiteboard
syn marker board => whiteboard
syn dry erase board => whiteboard
var dry-erase board => whiteboard
hyper board => whiteboard
syn bookcase => bookshelf
syn book shelf => bookshelf
hyper shelves => bookshelf
syn shelving unit => bookshelf
mod wooden bookshelf => bookshelf
var bookshelves => bookshelf
syn knapsack => backpack
loan rucksack => backpack
hyper bag => backpack
syn school bag => backpack
mod red backpack => backpack
var back pack => backpack
syn daypack => backpack
syn book bag => backpack
hyper bottle => water bottle
syn drinking bottle => water bottle
mod blue water bottle => water bottle
syn sports bottle => water bottle
syn reusable bottle => water bottle
syn bottle of water => water bottle
syn drink bottle => water bottle
syn ipad => tablet
syn tablet computer => tablet
mod black tablet => tablet
syn tablet pc => tablet
syn houseplant => plant
syn potted plant => plant
syn pot plant => plant
syn indoor plant => plant
mod green plant => plant
mod tall plant => plant
var plants => plant
syn floor lamp => lamp
syn standing lamp => lamp
syn reading lamp => lamp
mod tall lamp => lamp
var lamps => lamp
syn meeting table => table
syn conference table => table
mod wooden table => table
syn work table => table
syn trash can => trash bin
syn garbage can => trash bin
syn waste basket => trash bin
syn wastebasket => trash bin
syn rubbish bin => trash bin
syn dustbin => trash bin
hyper bin => trash bin
syn waste bin => trash bin
syn garbage bin => trash bin
syn litter bin => trash bin
syn recycling bin => trash bin
syn filing cabinet => cabinet
syn file cabinet => cabinet
mod metal cabinet => cabinet
mod grey cabinet => cabinet
syn drawer unit => cabinet
syn laser printer => printer
syn inkjet printer => printer
syn photocopier => printer
mod the printer please => printer
syn office printer => printer
typo bakcpack => backpack
typo backpak => backpack
typo rucksak => backpack
typo whitebord => whiteboard
typo monitr => desktop monitor
typo offce chair => office chair
typo prnter => printer
typo cabnet => cabinet
typo trashcan => trash bin
var Office-Chair => office chair
var where is the backpack? => backpack
loan bureau => desk
""",
    "living": """
syn couch => sofa
syn settee => sofa
mod grey sofa => sofa
syn three seater => sofa
hypo loveseat => sofa
loan divan => sofa
loan canape => sofa
var the couch => sofa
var sofas => sofa
syn throw pillow => cushion
hyper pillow => cushion
syn sofa cushion => cushion
var cushions => cushion
mod orange cushion => cushion
syn decorative pillow => cushion
syn couch pillow => cushion
syn scatter cushion => cushion
syn cocktail table => coffee table
var coffee-table => coffee table
syn centre table => coffee table
syn center table => coffee table
mod low wooden coffee table => coffee table
syn tv cabinet => tv stand
syn tv unit => tv stand
syn media console => tv stand
syn entertainment center => tv stand
syn television stand => tv stand
syn media cabinet => tv stand
syn television => tv
syn tv set => tv
syn flat screen tv => tv
syn telly => tv
syn television set => tv
syn smart tv => tv
syn flatscreen => tv
syn acoustic guitar => guitar
syn electric guitar => guitar
var guitars => guitar
typo gitar => guitar
typo guitra => guitar
hyper instrument => guitar
syn floor lamp => lamp
syn standing light => lamp
syn houseplant => plant
syn potted plant => plant
syn indoor plant => plant
syn bookcase => bookshelf
syn book shelf => bookshelf
hyper shelf => bookshelf
syn arm chair => armchair
syn easy chair => armchair
syn lounge chair => armchair
hyper chair => armchair
syn reading chair => armchair
loan fauteuil => armchair
syn recliner => armchair
syn end table => side table
syn occasional table => side table
syn accent table => side table
syn lamp table => side table
mod round side table => side table
syn flower vase => vase
mod blue vase => vase
var vases => vase
syn painting => picture
syn framed picture => picture
syn wall art => picture
syn artwork => picture
syn framed print => picture
syn photo => picture
syn the picture on the wall => picture
typo sofaa => sofa
typo cushon => cushion
typo coffe table => coffee table
typo armchiar => armchair
typo vaze => vase
typo pictrue => picture
typo televison => tv
""",
    "bedroom": """
syn double bed => bed
syn queen bed => bed
mod king size bed => bed
var beds => bed
var the bed => bed
syn bed pillow => pillow
var pillows => pillow
mod white pillow => pillow
hyper cushion => pillow
syn head pillow => pillow
syn night stand => nightstand
syn bedside table => nightstand
syn night table => nightstand
syn bedside cabinet => nightstand
var nightstands => nightstand
syn bed side table => nightstand
syn bedside lamp => lamp
syn table lamp => lamp
syn reading light => lamp
syn desk lamp => lamp
loan lampe => lamp
syn closet => wardrobe
loan armoire => wardrobe
syn clothes closet => wardrobe
syn clothes cabinet => wardrobe
var wardrobes => wardrobe
syn writing desk => desk
syn study desk => desk
syn computer desk => desk
mod wooden chair => chair
hyper seat => chair
var chairs => chair
syn dining chair => chair
loan rucksack => backpack
syn knapsack => backpack
syn school bag => backpack
mod blue backpack => backpack
syn daypack => backpack
syn gym bag => sports bag
syn duffel bag => sports bag
syn duffle bag => sports bag
syn holdall => sports bag
syn sport bag => sports bag
syn kit bag => sports bag
syn travel bag => sports bag
mod pink water bottle => water bottle
syn drinking bottle => water bottle
syn notebook computer => laptop
syn laptop computer => laptop
syn notebook => laptop
syn macbook => laptop
hyper computer => laptop
syn portable computer => laptop
var laptops => laptop
mod the laptop on the desk => laptop
syn houseplant => plant
mod small plant => plant
syn standing mirror => mirror
syn full length mirror => mirror
syn floor mirror => mirror
syn looking glass => mirror
var mirrors => mirror
syn laundry hamper => laundry basket
syn clothes hamper => laundry basket
syn hamper => laundry basket
syn clothes basket => laundry basket
syn washing basket => laundry basket
syn laundry bin => laundry basket
hyper basket => laundry basket
syn dirty clothes basket => laundry basket
typo nighstand => nightstand
typo wardrob => wardrobe
typo lapotp => laptop
typo mirorr => mirror
typo laundry baskit => laundry basket
typo pilow => pillow
""",
    "coco": """
syn man => person
syn woman => person
var people => person
syn human => person
syn child => person
syn pedestrian => person
syn bike => bicycle
syn push bike => bicycle
syn mountain bike => bicycle
syn automobile => car
syn sedan => car
syn taxi => car
syn motorbike => motorcycle
syn motor bike => motorcycle
syn plane => airplane
syn aeroplane => airplane
syn jet => airplane
syn aircraft => airplane
syn airliner => airplane
syn school bus => bus
syn double decker bus => bus
syn locomotive => train
syn railway train => train
syn lorry => truck
syn pickup truck => truck
syn ship => boat
syn sailboat => boat
syn canoe => boat
syn yacht => boat
syn stoplight => traffic light
syn traffic signal => traffic light
syn hydrant => fire hydrant
syn park bench => bench
syn pigeon => bird
syn seagull => bird
syn parrot => bird
syn kitten => cat
syn kitty => cat
syn puppy => dog
syn doggy => dog
syn pony => horse
syn stallion => horse
syn lamb => sheep
syn cattle => cow
syn bull => cow
syn calf => cow
var elephants => elephant
syn grizzly bear => bear
syn polar bear => bear
var zebras => zebra
var giraffes => giraffe
loan rucksack => backpack
syn knapsack => backpack
syn parasol => umbrella
syn brolly => umbrella
syn purse => handbag
syn shoulder bag => handbag
syn necktie => tie
syn bow tie => tie
syn luggage => suitcase
syn rolling suitcase => suitcase
syn flying disc => frisbee
syn ski => skis
syn pair of skis => skis
hyper ball => sports ball
syn soccer ball => sports ball
syn football => sports ball
syn basketball => sports ball
syn tennis ball => sports ball
syn bat => baseball bat
syn baseball mitt => baseball glove
syn mitt => baseball glove
syn skate board => skateboard
syn longboard => skateboard
syn surf board => surfboard
syn racquet => tennis racket
syn tennis racquet => tennis racket
syn plastic bottle => bottle
syn wineglass => wine glass
syn goblet => wine glass
syn mug => cup
syn coffee cup => cup
syn teacup => cup
var forks => fork
syn kitchen knife => knife
syn teaspoon => spoon
syn soup bowl => bowl
var bananas => banana
mod green apple => apple
syn sub sandwich => sandwich
var oranges => orange
var carrots => carrot
syn hotdog => hot dog
syn frankfurter => hot dog
syn slice of pizza => pizza
syn doughnut => donut
syn birthday cake => cake
syn dining chair => chair
hypo armchair => chair
syn sofa => couch
syn settee => couch
syn houseplant => potted plant
syn plant => potted plant
syn flower pot => potted plant
syn double bed => bed
syn kitchen table => dining table
hyper table => dining table
syn dinner table => dining table
syn loo => toilet
syn lavatory => toilet
syn television => tv
syn telly => tv
syn notebook computer => laptop
syn computer mouse => mouse
syn remote control => remote
syn tv remote => remote
syn clicker => remote
syn computer keyboard => keyboard
syn mobile phone => cell phone
syn smartphone => cell phone
syn cellphone => cell phone
syn iphone => cell phone
syn phone => cell phone
loan handy => cell phone
syn microwave oven => microwave
syn kitchen sink => sink
syn washbasin => sink
syn fridge => refrigerator
syn icebox => refrigerator
var books => book
syn novel => book
syn paperback => book
syn textbook => book
syn wall clock => clock
syn alarm clock => clock
syn flower vase => vase
syn pair of scissors => scissors
syn shears => scissors
syn teddy => teddy bear
syn stuffed animal => teddy bear
syn plush toy => teddy bear
syn hair dryer => hair drier
syn hairdryer => hair drier
syn blow dryer => hair drier
syn tooth brush => toothbrush
syn electric toothbrush => toothbrush
typo refridgerator => refrigerator
typo giraff => giraffe
typo elefant => elephant
typo bycicle => bicycle
typo motorcyle => motorcycle
typo umbrela => umbrella
typo sissors => scissors
typo skatebord => skateboard
typo tothbrush => toothbrush
typo sandwhich => sandwich
""",
}

HAND_ABSENT = {
    "office": """
sofa
couch
bed
refrigerator
fridge
toilet
bathtub
microwave
oven
toaster
guitar
piano
television
bicycle
car
dog
cat
giraffe
umbrella
suitcase
notebook computer
laptop
computer mouse
keyboard
mobile phone
wall clock
vase
mirror
pillow
wardrobe
sink
stove
fire extinguisher
coffee maker
kettle
coffee mug
scissors
stapler
projector
curtains
rug
painting
teddy bear
pizza
banana
headphones
""",
    "living": """
bed
toilet
refrigerator
desk
office chair
whiteboard
printer
backpack
water bottle
laptop
microwave
bathtub
sink
mirror
wardrobe
nightstand
piano
violin
dog
cat
bicycle
umbrella
suitcase
wall clock
ceiling fan
fireplace
christmas tree
aquarium
treadmill
trash can
coffee mug
""",
    "bedroom": """
sofa
couch
television
refrigerator
toilet
bathtub
shower
stove
microwave
printer
whiteboard
guitar
piano
bookcase
coffee table
vase
painting
wall clock
rug
curtains
dog
cat
trash can
tablet
mobile phone
umbrella
suitcase
""",
    "coco": """
guitar
piano
whiteboard
printer
lamp
mirror
wardrobe
nightstand
desk
bookshelf
pillow
trash can
curtain
rug
helmet
hat
shoe
sunglasses
wristwatch
camera
drum
violin
ladder
bucket
electric fan
calculator
stapler
candle
flag
lion
tiger
monkey
rabbit
chicken
duck
fish
snake
kangaroo
egg
tomato
potato
lemon
grape
strawberry
watermelon
tractor
helicopter
tent
""",
}


def _parse_pairs(text: str) -> list[tuple[str, str, str]]:
    out = []
    for line in text.strip().splitlines():
        kind, rest = line.split(" ", 1)
        query, label = (s.strip() for s in rest.split("=>"))
        out.append((kind, query, label))
    return out


def _typo(label: str) -> str:
    """A deterministic typo: the two letters after the first swapped in the longest word (transposition)."""
    words = label.split()
    i = max(range(len(words)), key=lambda j: len(words[j]))
    w = words[i]
    if len(w) < 5:
        return ""
    k = 2 if w[2] != w[3] else 1
    words[i] = w[:k] + w[k + 1] + w[k] + w[k + 2:]
    return " ".join(words)


def _plural(label: str) -> str:
    w = label.split()
    last = w[-1]
    if last.endswith(("s", "x", "ch", "sh")):
        last += "es"
    elif last.endswith("y") and last[-2:-1] not in "aeiou":
        last = last[:-1] + "ies"
    else:
        last += "s"
    return " ".join(w[:-1] + [last])


def hand_pairs() -> list[dict]:
    out = []
    for scene, text in HAND_PAIRS.items():
        for kind, query, label in _parse_pairs(text):
            if label not in SCENE_LABELS[scene]:
                raise ValueError(f"{scene}: intended class {label!r} of {query!r} is not a label of the scene")
            out.append({"scene": scene, "query": query, "label": label, "kind": kind, "source": "hand"})
    return out


def generated_pairs() -> list[dict]:
    """A typo and a plural of every scene label (each label once per scene)."""
    out = []
    for scene, labels in SCENE_LABELS.items():
        for label in labels:
            t = _typo(label)
            if t and t != label:
                out.append({"scene": scene, "query": t, "label": label, "kind": "typo", "source": "generated"})
            out.append({"scene": scene, "query": _plural(label), "label": label, "kind": "var",
                        "source": "generated"})
    return out


def absent_probes() -> list[dict]:
    out = []
    for scene, text in HAND_ABSENT.items():
        for q in text.strip().splitlines():
            out.append({"scene": scene, "query": q.strip(), "label": None, "kind": "absent", "source": "hand"})
    return out
